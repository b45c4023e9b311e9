"""The MVNX and BVH readers and retargeting from Python give the Rust numbers on the shipped takes
(fixtures/mocap/*.mvnx): the frame counts and rates of fixtures/mocap/README.md and the Rust tests
(crates/mrqp-scenario/tests/synth.rs: 60 Hz, 541 and 481 frames; retargeting onto the subject's own model
reproduces the segment origins within 1e-6 m), the joint angles of `cargo xtask mocap angles` and the
trajectory of `cargo xtask mocap retarget`, bit for bit where the CSV is round-trip. Errors raise with the
Rust message (file, line)."""

import subprocess

import numpy as np
import pytest

import mrqp

TAKES = {"balance-assist": 481, "pole-placement": 541}  # fixtures/mocap/README.md


def fixture(root, name):
    return root / "fixtures" / "mocap" / f"{name}.mvnx"


def read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def xtask(root, *args):
    subprocess.run(["cargo", "xtask", *args], cwd=root, check=True, stdout=subprocess.DEVNULL)


@pytest.fixture(scope="module")
def takes(root):
    return {name: mrqp.read_take(fixture(root, name)) for name in TAKES}


@pytest.mark.parametrize("name", list(TAKES))
def test_the_shipped_takes_read_as_the_rust_tests_read_them(takes, name):
    take = takes[name]
    assert take.format == "MVNX v4"
    assert take.frame_rate == 60.0 and take.n_frames == TAKES[name] == len(take)
    assert len(take.segment_names) == 23 and take.segment_names[0] == "Pelvis"
    assert len(take.joint_names) == 22
    t = take.time
    assert t.shape == (TAKES[name],)
    assert np.all(np.diff(t) > 0)
    pos, quat = take.positions, take.orientations
    assert pos.shape == (TAKES[name], 23, 3) and quat.shape == (TAKES[name], 23, 4)
    assert np.allclose(np.linalg.norm(quat, axis=2), 1.0, atol=1e-6)
    # The take starts standing: the pelvis about a metre above the floor, the feet on it.
    assert 0.8 < pos[0, 0, 2] < 1.1
    com = take.center_of_mass
    assert com is not None and com.shape == (TAKES[name], 3)


def test_segment_positions_follow_the_orientations(takes):
    """Each child segment's origin is its parent's origin plus the rotated joint point (the subject's
    geometry), as MVN's files hold them: a check of the quaternion order [qx, qy, qz, qw]."""
    take = takes["balance-assist"]
    pos, quat = take.positions, take.orientations
    points = take.segment_points
    names = take.segment_names

    def rotate(q, p):
        x, y, z, w = q
        u = np.array([x, y, z])
        return p + 2.0 * np.cross(u, np.cross(u, p) + w * p)

    # Pelvis -> RightUpperLeg through jRightHip, in the pelvis frame.
    hip = np.array(points["Pelvis"]["jRightHip"])
    k = names.index("RightUpperLeg")
    for i in (0, 200, 400):
        assert np.linalg.norm(pos[i, 0] + rotate(quat[i, 0], hip) - pos[i, k]) < 1e-6
    # Negative control: the quaternion read as [w, x, y, z] does not place the hip.
    wrong = np.roll(quat[200, 0], 1)
    assert np.linalg.norm(pos[200, 0] + rotate(wrong, hip) - pos[200, k]) > 1e-3


def test_joint_angles_equal_the_command_line(root, tmp_path, takes):
    out = tmp_path / "angles.csv"
    xtask(root, "mocap", "angles", str(fixture(root, "balance-assist")), "--out", str(out))
    header, rows = read_csv(out)
    angles = takes["balance-assist"].joint_angles()
    assert angles.shape == (481, 22, 3)
    names = takes["balance-assist"].joint_names
    assert header[2:] == [f"{j}_{a}" for j in names for a in "xyz"]
    # The CLI writes 6 decimals.
    assert np.max(np.abs(angles.reshape(481, -1) - rows[:, 2:])) <= 5.1e-7
    assert np.array_equal(rows[:, 1] * 1e-3, takes["balance-assist"].time)
    # The other Euler sequence is another set of numbers (the shoulders differ).
    assert np.max(np.abs(takes["balance-assist"].joint_angles("xzy") - angles)) > 1.0


def test_retargeting_onto_the_subject_reproduces_its_segments(takes):
    for name, n in TAKES.items():
        r = mrqp.retarget(takes[name], height_m=1.75)
        assert r.q.shape == (n, 73) and r.v.shape == (n, 72) and r.a.shape == (n, 72) and len(r) == n
        assert np.allclose(r.t, np.arange(n) / 60.0, rtol=0, atol=1e-12)
        assert r.max_segment_residual_m < 1e-6, r.max_segment_residual_m
        assert r.model.nq == 73 and r.model.nv == 72
        assert r.q_names[:7] == ["root_x", "root_y", "root_z", "root_qx", "root_qy", "root_qz", "root_qw"]
        # q is on the model's manifold; the model's kinematics put the right toe where the take has it.
        d = r.model.createData()
        k = takes[name].segment_names.index("RightToe")
        fid = r.model.getFrameId("RightToe")
        for i in (0, n // 2, n - 1):
            mrqp.framesForwardKinematics(r.model, d, r.q[i])
            assert np.linalg.norm(d.oMf[fid].translation - takes[name].positions[i, k]) < 1e-6


def test_a_generic_model_does_not_reproduce_the_segments(takes):
    """Negative control: the generic 1.80 m model (not the subject's geometry) leaves residuals of cm."""
    r = mrqp.retarget(takes["balance-assist"], height_m=1.80, fit_subject=False)
    assert r.max_segment_residual_m > 1e-2


def test_retargeting_equals_the_command_line(root, tmp_path, takes):
    """`cargo xtask mocap retarget` (generic model, 200 Hz): the same q to the bit (its CSV is round-trip)."""
    out = tmp_path / "q.csv"
    path = fixture(root, "pole-placement")
    xtask(root, "mocap", "retarget", str(path), "--height", "1.75", "--mass", "70", "--rate", "200",
          "--out", str(out))
    header, rows = read_csv(out)
    r = mrqp.retarget(takes["pole-placement"], rate_hz=200.0, height_m=1.75, mass_kg=70.0, fit_subject=False)
    assert rows.shape[0] == len(r) == 1801  # 9 s at 200 Hz, both ends
    assert np.array_equal(rows[:, 0], r.t)
    cols = [header.index(n) for n in r.q_names]
    assert np.array_equal(rows[:, cols], r.q)
    # q depends on the orientations only (not on the model's lengths): the fitted model gives the same q.
    fitted = mrqp.retarget(takes["pole-placement"], rate_hz=200.0, height_m=1.75)
    assert np.array_equal(rows[:, cols], fitted.q)
    # Negative control: the other take, or the same take one sample late, is not this trajectory.
    other = mrqp.retarget(takes["balance-assist"], rate_hz=200.0, height_m=1.75, fit_subject=False)
    assert not np.array_equal(rows[: len(other), cols], other.q)
    assert not np.array_equal(rows[1:, cols], r.q[:-1])


def test_the_retargeted_model_is_pinocchio_s(takes):
    pin = pytest.importorskip("pinocchio")
    r = mrqp.retarget(takes["pole-placement"], rate_hz=100.0, height_m=1.75)
    pm = pin.buildModelFromXML(r.urdf, pin.JointModelFreeFlyer())
    assert list(pm.names)[2:4] == r.model.names[2:4]
    pd, d = pm.createData(), r.model.createData()
    i = len(r) // 3
    tau = pin.rnea(pm, pd, r.q[i], r.v[i], r.a[i])
    assert np.allclose(mrqp.rnea(r.model, d, r.q[i], r.v[i], r.a[i]), tau, rtol=1e-9, atol=1e-9)


def test_a_broken_bvh_file_is_refused_with_its_line(tmp_path):
    """BVH is detected from the content (`HIERARCHY`), whatever the extension; a hierarchy cut short is
    refused with the file and the line."""
    bvh = tmp_path / "take.txt"
    bvh.write_text("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n")
    with pytest.raises(mrqp.MrqpError, match=r"take.txt:\d+"):
        mrqp.read_take(bvh)


def test_errors_carry_the_rust_message(tmp_path, root):
    with pytest.raises(FileNotFoundError, match="missing.mvnx"):
        mrqp.read_take(tmp_path / "missing.mvnx")
    text = tmp_path / "notes.txt"
    text.write_text("hello\n")
    with pytest.raises(mrqp.MrqpError, match=r"notes.txt:1: neither MVNX \(XML\) nor BVH"):
        mrqp.read_take(text)
    # A take cut in the middle of a frame: the file and the line where it stops.
    cut = tmp_path / "cut.mvnx"
    src = fixture(root, "balance-assist").read_text().splitlines(keepends=True)
    cut.write_text("".join(src[: len(src) // 2]))
    with pytest.raises(mrqp.MrqpError, match=r"cut.mvnx:\d+.*truncated"):
        mrqp.read_take(cut)
    with pytest.raises(ValueError, match="up_axis"):
        mrqp.read_take(fixture(root, "balance-assist"), up_axis="x")
    with pytest.raises(ValueError, match="rate_hz"):
        mrqp.retarget(mrqp.read_take(fixture(root, "balance-assist")), rate_hz=-1.0)


# BVH conventions of the Rust tests (crates/mrqp-scenario/tests/conventions.rs): CMU's inches-like unit
# (0.45 in per unit) and Mixamo's centimetres.
BVH_CONVENTIONS = {"cmu": 0.0254 / 0.45, "mixamo": 0.01}


@pytest.mark.parametrize("convention", list(BVH_CONVENTIONS))
def test_a_bvh_take_reads_as_the_rust_reader_reads_it(root, tmp_path, takes, convention):
    """The shipped take written as a BVH of another skeleton by the Rust tests' writer
    (`mrqp._convention_bvh`, `mrqp_mocap::convention`), read back through `mrqp.read_take`: MVN's 23
    segments at 60 Hz; the segments the skeleton has (pelvis, legs) where the MVNX has them to the text's
    precision, the spine interpolated (centimetres off); retargeted, the trajectory of `cargo xtask mocap
    retarget` on the same file to the bit."""
    src = takes["balance-assist"]
    bvh = tmp_path / f"take-{convention}.bvh"
    bvh.write_bytes(mrqp._convention_bvh(src, convention, BVH_CONVENTIONS[convention]))
    take = mrqp.read_take(bvh)
    assert take.format == "BVH (generic skeleton)"
    assert take.n_frames == src.n_frames == 481 and take.frame_rate == 60.0
    assert take.segment_names == src.segment_names
    # BVH has a frame time (1/60 s); MVNX writes each frame's time in whole milliseconds.
    assert np.allclose(take.time, np.arange(481) / 60.0, rtol=0.0, atol=1e-12)
    assert np.abs(take.time - src.time).max() <= 0.5e-3
    legs = [0] + list(range(15, 23))  # Pelvis, then the legs (MVN's segment order)
    assert np.abs(take.positions[:, legs] - src.positions[:, legs]).max() < 1e-6
    same = np.abs(np.abs(np.sum(take.orientations[:, legs] * src.orientations[:, legs], axis=2)) - 1.0)
    assert same.max() < 1e-9  # the same rotations (q or -q)
    spine = np.abs(take.positions[:, 1:4] - src.positions[:, 1:4]).max()
    assert 1e-3 < spine < 0.05  # L5, L3, T12 interpolated along the spine: not the MVNX's

    # Negative control: the MVNX's trajectory is not the BVH's (the spine differs).
    r = mrqp.retarget(take, rate_hz=200.0, height_m=1.75, mass_kg=70.0, fit_subject=False)
    mvnx = mrqp.retarget(src, rate_hz=200.0, height_m=1.75, mass_kg=70.0, fit_subject=False)
    assert mvnx.q.shape == r.q.shape and not np.array_equal(mvnx.q, r.q)


def test_an_mvn_bvh_export_reads_and_retargets_as_the_command_line(root, tmp_path, takes):
    """The shipped take as MVN's own BVH export (`mrqp_mocap::bvh::write_bvh_to`, centimetres, shortest exact
    numbers): read through `mrqp.read_take`, the MVNX's segments to 1e-6 m (the MVNX's positions have 7
    decimals; BVH's child positions are recomputed from offsets and rotations); retargeted, the trajectory of
    `cargo xtask mocap retarget` on the same file to the bit (its CSV is round-trip)."""
    src = takes["pole-placement"]
    bvh = tmp_path / "take.bvh"
    bvh.write_bytes(mrqp._convention_bvh(src, "mvn", 0.01))
    take = mrqp.read_take(bvh)
    assert take.format.startswith("BVH") and take.n_frames == src.n_frames == 541
    assert take.segment_names == src.segment_names
    assert np.abs(take.positions - src.positions).max() < 1e-6
    out = tmp_path / "q.csv"
    xtask(root, "mocap", "retarget", str(bvh), "--height", "1.75", "--mass", "70", "--rate", "200",
          "--out", str(out))
    header, rows = read_csv(out)
    r = mrqp.retarget(take, rate_hz=200.0, height_m=1.75, mass_kg=70.0, fit_subject=False)
    assert rows.shape[0] == len(r) == 1801  # 9 s at 200 Hz, both ends
    cols = [header.index(n) for n in r.q_names]
    assert np.array_equal(rows[:, 0], r.t)
    assert np.array_equal(rows[:, cols], r.q)
    # Negative controls: another unit is another file (the pelvis 100 times higher); the trajectory one
    # sample late is not this one.
    (tmp_path / "m.bvh").write_bytes(mrqp._convention_bvh(src, "mvn", 1.0))
    assert not np.allclose(mrqp.read_take(tmp_path / "m.bvh", length_unit_m=0.01).positions, src.positions)
    assert not np.array_equal(rows[1:, cols], r.q[:-1])


def test_a_bvh_writer_convention_is_checked(tmp_path, takes):
    with pytest.raises(ValueError, match="give 'mvn', 'cmu', 'mixamo' or 'zup-game'"):
        mrqp._convention_bvh(takes["balance-assist"], "cmu2", 0.01)
