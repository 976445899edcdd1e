"""Shape memory, kinetics, robustness and the public API of the ROM."""
import dataclasses
import math

import numpy as np
import pytest

from solver import scenes, simulate
from solver.materials import fig3a_validation
from solver.rom import RomModel, simulate_rom
from solver.scenes import Protocol, RigidObject, Step, table1

VAL = fig3a_validation(0.1)


def _state(m):
    names = ["_e", "_h", "_g", "_hs", "_sr", "_pH", "_T", "_F", "_t"]
    names += ["_Q"] if m.kernel == "planar" else ["_X", "_q", "_fc"]
    return {k: getattr(m, k).copy() for k in names}


def test_shape_locking_and_recovery_emerge():
    """Table 1, unload (pH 2) at 295 K, then reheat at pH 2: the locked bending is kept
    right after unloading, creeps back at 295 K (PLA: a_T tau E0/E_inf ~ 6e3 s) and is
    recovered at 360 K. Nothing is scripted: SMP branches and gel states only."""
    sc = scenes.bending_block(3, 20, 0.5, gel=VAL)
    steps = table1().steps + (Step(pH=2.0, T_K=295.0, duration_s=60.0),
                              Step(pH=2.0, T_K=295.0, duration_s=3540.0),
                              Step(pH=2.0, T_K=360.0, duration_s=3600.0))
    r = simulate_rom(sc, Protocol(steps))
    a = r.history["bending_angle_deg"]
    assert r.converged and a[6] > 1.0
    fix_now, fix_1h, rec = a[7] / a[6], a[8] / a[6], a[9] / a[6]
    assert fix_now > 0.85                 # ~ 1 - E_inf / E_0 = 0.93
    assert 0.3 < fix_1h < 0.7             # ~ 0.93 exp(-3600 s / 6.3e3 s) = 0.53
    assert rec < 0.01
    # without cooling the same unloading loses the shape at once
    steps_hot = table1().steps[:6] + (Step(pH=2.0, T_K=360.0, duration_s=1800.0),)
    a_hot = simulate_rom(sc, Protocol(steps_hot)).history["bending_angle_deg"]
    assert a_hot[-1] / a_hot[-2] < 0.05


@pytest.mark.parametrize("law,scene", [
    ("compliant", "bending"), ("confined", "bending"), ("compliant", "curling"),
    ("compliant", "bending-nh")])
def test_creep_does_not_depend_on_the_step_size(law, scene):
    """A block held at pH 8, 360 K while its rubbery wall creeps: the same 6 h hold in 6
    or in 200 steps ends at the same bending (the viscoelastic state is integrated, not
    re-linearised per step). The compliant law once expanded a core's stretch gradient
    with the step's algorithmic wall modulus: 1.3643 deg after 6 steps, 1.3263 after
    600 (2 x 4 block)."""
    from solver.materials.smp_params import get_smp_preset
    smp = get_smp_preset("liu").with_(strain_law="neo_hookean") if scene.endswith("nh") else "liu"
    sc = (scenes.bending_block(2, 4, 1.0, gel=VAL, smp=smp) if scene.startswith("bending") else
          scenes.curling_block(4, 1.0, Lh=1, xi_t_mm=0.0, gel=VAL, smp=smp))
    out = []
    for n in (6, 200):
        m = RomModel(sc, equilibrium=True, section_law=law)
        for p in np.linspace(2.0, 8.0, 7)[1:]:
            assert m.step(float(p), 360.0, 3600.0).ok
        for _ in range(n):
            assert m.step(8.0, 360.0, 6 * 3600.0 / n).ok
        out.append(float(m.bending_angle_deg()[0, 0]))
    assert out[0] > 0.5
    assert out[1] == pytest.approx(out[0], rel=5e-4), out


def test_gel_kinetics_first_order_in_J():
    sc = scenes.bending_block(1, 2, 0.0, gel=VAL)
    tau = 1000.0
    m = RomModel(sc, tau_gel_s=tau)
    from solver.rom._gel_fiber import jfree_ln
    gp, lnJ = m.gp, m.lnJ
    J = lambda p: math.exp(jfree_ln(p, gp[12], gp[13], lnJ))    # noqa: E731
    assert m.step(8.0, 360.0, 0.0).ok
    np.testing.assert_allclose(m.gel_effective_pH(), 2.0)       # dt = 0: nothing moves
    assert m.step(8.0, 360.0, tau).ok
    J_eff = J(float(m.gel_effective_pH()[0, 0]))
    expect = J(8.0) + (J(2.0) - J(8.0)) * math.exp(-1.0)
    assert J_eff == pytest.approx(expect, rel=1e-9)
    assert m.step(8.0, 360.0, 1e9).ok
    np.testing.assert_allclose(m.gel_effective_pH(), 8.0)
    # default time constant R^2 / D: tens of hours for the paper's cores
    m2 = RomModel(scenes.bending_block(3, 2, 0.5))
    assert 3e4 < m2.cell_tau.min() < m2.cell_tau.max() < 3e5


@pytest.mark.parametrize("kernel", ["planar", "3d"])
def test_hard_stimuli_never_blow_up(kernel):
    """Glassy SMP next to a strongly swelling gel, pH 2 -> 8 in one step, 100 layers,
    T jumps, dt = 0 and 1e9 s: every step converges (or fails cleanly), no NaN."""
    sc = scenes.bending_block(3, 100, 0.5, gel=VAL)
    _hard_stimuli(RomModel(sc, kernel=kernel, T0_K=295.0, tau_gel_s=10.0))


def _hard_stimuli(m):
    """Glassy / rubbery and pH 2 <-> 8 jumps, dt 0 and 1e9 s: every step converges and
    the whole state stays finite; returns the bending angle after each step."""
    angles = []
    for pH, T, dt in [(8.0, 295.0, 0.0), (8.0, 295.0, 1e9), (2.0, 360.0, 0.0),
                      (8.0, 360.0, 1e9), (8.0, 295.0, 0.0), (2.0, 295.0, 1e9),
                      (8.0, 360.0, 0.0), (2.0, 295.0, 0.0)]:
        st = m.step(pH, T, dt)
        assert st.ok, (pH, T, dt, st)
        for v in _state(m).values():
            assert np.all(np.isfinite(v))
        assert np.isfinite(m.bending_angle_deg()).all()
        angles.append(float(m.bending_angle_deg()[0, 0]))
    return angles


@pytest.mark.parametrize("strain_law", ["svk", "neo_hookean"])
def test_compliant_law_hard_stimuli_never_blow_up(strain_law):
    """The same stimuli through the compliant cell law (lateral Newton per core) with
    either finite-strain form of the SMP wall: 100 layers of a 2-column block, glassy /
    rubbery jumps, pH 2 <-> 8 in one step, dt 0 and 1e9 s."""
    from solver.materials.smp_params import get_smp_preset
    smp = get_smp_preset("liu").with_(strain_law=strain_law)
    angles = _hard_stimuli(RomModel(scenes.bending_block(2, 100, 1.0, gel=VAL, smp=smp),
                                    section_law="compliant", T0_K=295.0, tau_gel_s=10.0))
    assert max(angles) > 20.0, angles          # the rubbery, swollen block did bend


@pytest.mark.parametrize("law", ["confined", "compliant"])
@pytest.mark.parametrize("builder", [
    lambda: scenes.bending_block(3, 10, 0.5, gel=VAL, smp="liu"),
    lambda: scenes.curling_block(10, 1.0, Lh=1, gel=VAL, smp="liu"),
    lambda: scenes.gripper(3, Lv=4, gel=VAL, smp="liu"),
])
def test_stimuli_at_the_ends_of_their_valid_range_never_blow_up(builder, law):
    """pH 0 <-> 14 and 200 <-> 450 K (the ranges ``step`` accepts) in single steps of 0,
    600 s and 1e12 s, gel in equilibrium and with 10 s kinetics: every step converges
    and the state stays finite."""
    sc = builder()
    for eq in (True, False):
        m = RomModel(sc, section_law=law, equilibrium=eq, tau_gel_s=10.0, T0_K=295.0,
                     elements_per_unit=1)
        for pH, T, dt in [(14.0, 450.0, 1e9), (0.0, 200.0, 1e9), (14.0, 200.0, 0.0),
                          (14.0, 450.0, 1e12), (0.0, 450.0, 1e12), (14.0, 200.0, 1e12),
                          (7.0, 450.0, 600.0), (0.0, 200.0, 600.0)]:
            st = m.step(pH, T, dt)
            assert st.ok, (pH, T, dt, st)
            for k, v in _state(m).items():
                assert np.all(np.isfinite(v)), (k, pH, T, dt)
        assert np.isfinite(m.bending_angle_deg()).all()


@pytest.mark.parametrize("kernel", ["planar", "3d"])
def test_impossible_step_fails_cleanly_with_state_untouched(kernel):
    sc = scenes.bending_block(3, 10, 0.5, gel=VAL)
    m = RomModel(sc, kernel=kernel, equilibrium=True, max_cutbacks=3)
    assert m.step(6.0, 360.0, 60.0).ok
    before = _state(m)
    st = m.step(6.0, 360.0, 60.0, tip_force_N=(0.0, 0.0, -1e8))    # crushes every fibre
    assert not st.ok and not st.converged[0]
    for k, v in _state(m).items():
        np.testing.assert_array_equal(v, before[k], err_msg=k)
    assert m.step(7.0, 360.0, 60.0).ok                              # and it carries on


def test_gripper_contact_is_frictionless_penalty():
    sc = scenes.gripper(2, 8, 1.0, gel=VAL, object_shape="sphere")
    # a sphere just below the finger tips: 0.8 mm gap to the finger tubes (radius D/2)
    sc = dataclasses.replace(sc, obj=RigidObject("sphere", (0.0, 0.0, -85.0), 29.5))
    free = RomModel(sc, equilibrium=True, penalty_N_per_mm=0.0)
    m = RomModel(sc, equilibrium=True)
    for pH in (4.0, 6.0, 8.0):
        assert m.step(pH, 360.0, 3600.0).ok and free.step(pH, 360.0, 3600.0).ok
    f = m.contact_force_N()[0]
    assert np.all(f > 0.0)
    # the object stops the fingers: their tips stay farther from the axis than free ones
    r_free = np.linalg.norm(free.tip_position_mm()[0][:, :2], axis=1)
    r_con = np.linalg.norm(m.tip_position_mm()[0][:, :2], axis=1)
    assert np.all(r_con > r_free)
    # the centreline tube (radius D/2) penetrates the sphere by at most force / k
    c = np.array(sc.obj.center_mm)
    d = np.linalg.norm(m.node_positions_mm()[0] - c, axis=-1) - sc.obj.radius_mm - 10.0
    assert d.min() > -(f.max() / sc.obj.penalty_N_per_mm + 0.05)
    # fingers are mirror images
    np.testing.assert_allclose(f[0], f[1], rtol=1e-9)


def test_simulate_entry_and_result_fields():
    sc = scenes.bending_block(3, 4, 0.5)
    r = simulate(sc, model="rom")
    assert r.model == "rom" and r.converged
    assert r.centerline_mm.shape == (5, 3) and r.tip_position_mm.shape == (3,)
    np.testing.assert_allclose(r.tip_position_mm, r.centerline_mm[-1])
    assert len(r.history["time_s"]) == 7 and r.history["time_s"][-1] == pytest.approx(7 * 3600)
    for k in ("pH", "T_K", "bending_angle_deg", "tip_position_mm", "converged", "iterations"):
        assert len(r.history[k]) == 7
    assert r.wall_time_s > 0


@pytest.mark.parametrize("call,name", [
    (lambda m: m.step(15.0, 300.0, 1.0), "pH"),
    (lambda m: m.step(np.full(3, 4.0), 300.0, 1.0), "pH"),
    (lambda m: m.step(np.array([4.0, np.nan]), 300.0, 1.0), r"pH_per_zone has entry nan"),
    (lambda m: m.step(4.0, np.array([[300.0, 451.0]]), 1.0), r"T_per_zone has entry 451.0"),
    (lambda m: m.step(4.0, 100.0, 1.0), "T_per_zone"),
    (lambda m: m.step(np.full((2, 2), 4.0), 300.0, 1.0), r"pH_per_zone has shape \(2, 2\)"),
    (lambda m: m.step(np.full((1, 2, 1), 4.0), 300.0, 1.0), r"pH_per_zone has shape"),
    (lambda m: m.step([4.0, 14.5], 300.0, 1.0), r"pH_per_zone has entry 14.5"),
    (lambda m: m.step(np.array([4, 15]), 300.0, 1.0), r"pH_per_zone has entry 15.0"),
    (lambda m: m.step(4.0, 300.0, -1.0), "dt_s"),
    (lambda m: m.step(4.0, 300.0, float("nan")), "dt_s"),
    (lambda m: m.step(4.0, 300.0, 1.0, tip_force_N=(0.0, 1.0, 0.0)), "out-of-plane"),
    (lambda m: m.step(4.0, 300.0, 1.0, tip_force_N=(1.0, 2.0)), "tip_force_N"),
])
def test_bad_input_is_refused(call, name):
    m = RomModel(scenes.bending_block(3, 2, 0.5))
    with pytest.raises(ValueError, match=name):
        call(m)


def test_a_refused_step_changes_nothing_and_later_steps_match_a_fresh_model():
    sc = scenes.bending_block(3, 2, 0.5)
    a, b = RomModel(sc, batch_size=2), RomModel(sc, batch_size=2)
    a.step(5.0, 360.0, 600.0)
    assert a._entry                            # the direct call of the compiled kernel
    x0 = a.node_positions_mm().copy()
    with pytest.raises(ValueError, match="T_per_zone"):
        a.step(np.full((2, 2), 6.0), np.array([[360.0, 360.0], [360.0, np.inf]]), 600.0)
    np.testing.assert_array_equal(a.node_positions_mm(), x0)
    b.step(5.0, 360.0, 600.0)
    # every form of stimulus and mask goes through the same kernel as the dispatcher's
    for pH, T, act in ((6.0, 360.0, None), ([7.0, 6.5], np.array([360.0, 340.0]), [True, False]),
                       (np.array([[7.5, 7.0], [6.0, 6.0]]), 330.0, np.array([False, True])),
                       (np.array([8, 8]), 360, (True, True))):
        sa = a.step(pH, T, 600.0, active=act)
        pHb = np.broadcast_to(np.asarray(pH, float), (2, 2)).copy()
        Tb = np.broadcast_to(np.asarray(T, float), (2, 2)).copy()
        actb = np.ones(2, bool) if act is None else np.asarray(act, bool)
        conv, its, ns = np.zeros(2, bool), np.zeros(2, np.int64), np.zeros(2, np.int64)
        b._run(pHb, Tb, np.full(2, 600.0), np.zeros((2, 3)), actb, conv, its, ns)
        np.testing.assert_array_equal(a.node_positions_mm(), b.node_positions_mm())
        np.testing.assert_array_equal(sa.iterations, its)
        assert sa.ok


def test_bad_options_are_refused():
    sc = scenes.bending_block(3, 2, 0.5)
    with pytest.raises(ValueError, match="elements_per_unit"):
        RomModel(sc, elements_per_unit=3)
    with pytest.raises(ValueError, match="kernel"):
        RomModel(scenes.curling_block(3, 0.5), kernel="planar")
