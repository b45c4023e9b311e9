"""The human generator gives the Rust numbers: the URDF text of `cargo xtask human` (the committed fixture
fixtures/human/mvn_human_1.75m_70kg_male.urdf, the model the Pinocchio golden case `mvn_human` reads), its
mass and sizes."""

import pytest

import mrqp


def test_human_urdf_equals_the_fixture_written_by_rust(root):
    model, urdf = mrqp.human(1.75, 70.0, "male")
    fixture = (root / "fixtures/human/mvn_human_1.75m_70kg_male.urdf").read_text()
    assert urdf == fixture
    assert (model.nq, model.nv) == (73, 72)  # free flyer (7, 6) + 22 joints x 3 revolute DoF
    assert abs(model.total_mass() - 70.0) <= 1e-9 * 70.0


def test_other_parameters_give_another_model():
    """Negative control: another sex or mass is not the fixture's model."""
    _, male = mrqp.human(1.75, 70.0, "male")
    _, female = mrqp.human(1.75, 70.0, "female")
    heavy, heavy_urdf = mrqp.human(1.75, 80.0, "male")
    assert female != male and heavy_urdf != male
    assert abs(heavy.total_mass() - 80.0) <= 1e-9 * 80.0


def test_segment_points_change_the_model():
    """A segment point (the right knee centre in the right upper leg, m) lengthens that segment."""
    base, base_urdf = mrqp.human(1.75, 70.0, "male")
    points = {"RightUpperLeg": {"jRightKnee": (0.0, 0.0, -0.5)}}
    model, urdf = mrqp.human(1.75, 70.0, "male", segment_points=points)
    assert urdf != base_urdf
    assert model.nq == base.nq
    with pytest.raises(mrqp.MrqpError, match="non-finite"):
        mrqp.human(1.75, 70.0, "male", segment_points={"RightUpperLeg": {"jRightKnee": (0.0, float("nan"), 0.0)}})
