"""The controller from Python: built from a scenario file by the scenario crate's own system builder (the
controller `mrqp scenario` runs: the same entities, contacts and first states as the run's log), stepped on
numpy states. A step through numpy equals the same step through plain Rust vectors to the bit; bad shapes,
dtypes, NaN and foreign handles raise with the Rust message."""

import numpy as np
import pytest

import mrqp


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    return mrqp.run_scenario("balance-assist", out=out, duration_s=0.05)["log"]


def controller(**overrides):
    return mrqp.Controller.from_scenario("balance-assist", **overrides)


def states_of(c):
    return [(q.copy(), v.copy()) for q, v in c.initial_states()]


def test_it_is_the_controller_the_scenario_runs(log):
    c = controller()
    assert c.entity_names == ["jvrc1", "human", "pole"]
    assert c.dt == pytest.approx(1.0 / 200.0)
    # The run's log has a wrench column per contact of its controller, in the controller's order.
    wrench_cols = [col[: -len("_fx_n")] for col in log.columns if col.endswith("_fx_n")]
    assert [n for n in wrench_cols if n in c.contact_names] == c.contact_names
    assert {"robot_com", "robot_posture", "human_posture"} <= set(c.task_names)
    # The first row of the log is the run's first state: the controller's initial states, to the bit.
    first = log.iloc[0]
    for (q, _), name, model in zip(c.initial_states(), c.entity_names, c.models):
        assert q.shape == (model.nq,)
        cols = [col for col in log.columns if col.startswith(f"{name}_q")]
        assert len(cols) == model.nq, (name, cols[:3])
        assert np.array_equal(first[cols].to_numpy(dtype=float), q), name


def test_another_file_value_is_another_controller():
    """Negative control: the file's values reach the controller (rate, robot CoM weight)."""
    c = controller(rate_hz=1000.0)
    assert c.dt == pytest.approx(1e-3)
    s = states_of(c)
    a = controller().step(s).objective
    b = controller(tasks={"robot_com": {"weight": 10.0}}).step(s).objective
    assert a != b


def test_a_numpy_step_equals_the_rust_step_to_the_bit():
    """Two controllers from the same file: one stepped through numpy (views in, preallocated arrays out),
    the other through Python lists into Rust vectors. Five ticks, moving states, the grips made at tick 2."""
    c1, c2 = controller(), controller()
    s = states_of(c1)
    rng = np.random.default_rng(11)
    for tick in range(5):
        if tick == 2:
            for c in (c1, c2):
                for g in c.robot_grips:
                    c.set_contact_active(g, True)
        out = c1.step(s)
        acc, tau, wrenches, objective = c2._step_lists([(q.tolist(), v.tolist()) for q, v in s])
        assert out.status in ("Solved", "AlmostSolved") and not out.fallback
        for a_np, a_rs in zip(out.accelerations, acc):
            assert np.array_equal(a_np, np.array(a_rs))
        for t_np, t_rs in zip(out.torques, tau):
            assert np.array_equal(t_np, np.array(t_rs))
        assert np.array_equal(out.wrenches, np.array(wrenches))
        assert out.objective == objective
        assert out.contact_active.shape == (len(c1.contact_names),)
        assert out.timings_us[-1] > 0
        # Next state: a small random velocity change.
        s = [(q, v + 1e-3 * rng.normal(size=v.shape)) for q, v in s]
    # The output arrays are the controller's, overwritten by the next step (no array per step).
    again = c1.step(s)
    assert again.accelerations[0] is out.accelerations[0] and again.wrenches is out.wrenches


def test_a_nearby_state_changes_the_step():
    """Negative control of the bitwise comparison: a joint velocity 1e-9 rad/s away gives other numbers."""
    c1, c2 = controller(), controller()
    s = states_of(c1)
    a = c1.step(s).accelerations[0].copy()
    q, v = s[0]
    v2 = v.copy()
    v2[10] += 1e-9
    acc, *_ = c2._step_lists([(x.tolist(), y.tolist()) for x, y in [(q, v2)] + s[1:]])
    assert not np.array_equal(a, np.array(acc[0]))


def test_strided_states_give_the_same_step():
    c1, c2 = controller(), controller()
    s = states_of(c1)
    wide = [(np.repeat(q, 2)[::2], np.repeat(v, 2)[::2]) for q, v in s]
    assert mrqp._read_mode(wide[0][0]) == "strided copy" and mrqp._read_mode(s[0][0]) == "copy"
    a = c1.step(s)
    b = c2.step(wide)
    assert all(np.array_equal(x, y) for x, y in zip(a.accelerations, b.accelerations))


def test_task_targets_through_typed_handles():
    c = controller()
    s = states_of(c)
    base = c.step(s).accelerations[0].copy()
    com = c.robot_com
    assert isinstance(com, mrqp.ComTaskId) and com.name == "robot_com"
    c.set_com_target(com, np.array([0.05, 0.0, 0.8]))
    moved = c.step(s).accelerations[0].copy()
    assert not np.array_equal(base, moved)
    # A handle of another kind is refused by type, before any lookup.
    with pytest.raises(TypeError):
        c.set_com_target(c.human_posture, np.zeros(3))
    with pytest.raises(TypeError):
        c.set_contact_active(com, True)
    # The human's references: posture (q, v, a) and palms.
    q_h, v_h = s[1]
    c.set_posture_target(c.human_posture, q_h, np.zeros_like(v_h), np.zeros_like(v_h))
    right, _ = c.human_palms
    mrqp.framesForwardKinematics(c.models[1], d := c.models[1].createData(), q_h)
    palm = d.oMf[c.models[1].getFrameId("RightPalm")]
    c.set_frame_target(right, palm, np.zeros(6), np.zeros(6))
    c.set_mirrored_hand_inputs(c.robot_hands[0], palm.inverse() * palm, palm)
    assert c.step(s).status in ("Solved", "AlmostSolved")
    with pytest.raises(ValueError, match="length 2, expected 3"):
        c.set_com_target(com, np.zeros(2))


def test_a_handle_of_another_controller_is_refused():
    a, b = controller(), mrqp.Controller.from_scenario("pole-placement")
    with pytest.raises(mrqp.MrqpError, match="not made by this controller's builder"):
        a.set_com_target(b.robot_com, np.zeros(3))


def test_bad_states_raise_with_the_rust_message():
    c = controller()
    s = states_of(c)
    with pytest.raises(ValueError, match="2 states given for 3 entities"):
        c.step(s[:2])
    bad = list(s)
    bad[1] = (s[1][0][:-1], s[1][1])
    with pytest.raises(ValueError, match=r"states\[1\] \(human\) q must have shape|length 72, expected 73"):
        c.step(bad)
    bad[1] = (s[1][0].astype(np.float32), s[1][1])
    with pytest.raises(TypeError, match="float64"):
        c.step(bad)
    q = s[0][0].copy()
    q[12] = np.nan
    with pytest.raises(mrqp.MrqpError, match="state of entity 0: q is not finite"):
        c.step([(q, s[0][1])] + s[1:])
    bad[1] = (s[1][0].reshape(1, -1), s[1][1])
    with pytest.raises(ValueError, match="shape"):
        c.step(bad)
    with pytest.raises(TypeError, match=r"\(q, v\) pair"):
        c.step([s[0][0], s[1], s[2]])
    # Nothing was changed by the refused steps.
    assert c.step(s).status in ("Solved", "AlmostSolved")


def test_scenario_errors():
    with pytest.raises(FileNotFoundError, match="no-such.toml"):
        mrqp.Controller.from_scenario("/tmp/no-such.toml")
    with pytest.raises(mrqp.MrqpError, match="human.mass_kg"):
        controller(human={"mass_kg": 7000.0})


def _largest_pause(call):
    """Runs `call()` while a second Python thread counts; the longest the counter stood still during the
    call, as a fraction of the call's duration (1.0: the thread never ran)."""
    import threading
    from time import perf_counter

    ticks, stop = [], threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(perf_counter())

    t = threading.Thread(target=count)
    t.start()
    while not ticks:  # the counter runs before the call starts
        pass
    t0 = perf_counter()
    call()
    t1 = perf_counter()
    stop.set()
    t.join()
    inside = [t0] + [x for x in ticks if t0 < x < t1] + [t1]
    return max(b - a for a, b in zip(inside, inside[1:])) / (t1 - t0)


def test_a_second_thread_runs_while_steps_run():
    """The steps run without the GIL: another Python thread keeps running during them. Negative control:
    the same steps with the GIL held (`release_gil=False`) stop that thread for the whole call."""
    c = controller()
    s = states_of(c)
    per_step = c._time_step(s, 3)
    n = max(5, int(0.2 / per_step))  # about 0.2 s of steps
    assert _largest_pause(lambda: c._time_step(s, n)) < 0.3
    assert _largest_pause(lambda: c._time_step(s, n, release_gil=False)) > 0.7
    # step() itself, call by call (a step is 1-5 ms): the thread runs inside a call. With the GIL held it
    # could run only before the call starts or after it returns (a switch interval of 0.1 ms), so its
    # longest pause would be the whole Rust step, most of the call. On a loaded machine the thread does
    # not always wake up within one step: one call in 15 is asked for.
    import sys

    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-4)
    try:
        assert min(_largest_pause(lambda: c.step(s)) for _ in range(15)) < 0.5
    finally:
        sys.setswitchinterval(old)
