"""The L-system engine: the thesis's classic systems (2.2, 4.1) against closed forms and a
naive twin, ABOP's parametric and stochastic productions, the 3D turtle, and the cap."""

import math

import numpy as np
import pytest

from fractscape.vegetation.lsystem import PLANAR, UPRIGHT, LSystem, LSystemError, derive_many, interpret_many, pack
from tests.conftest import with_threads
from tests.naive import rewrite_text, turtle_2d

KOCH = LSystem("F", ["F -> F+F--F+F"], name="Koch curve")
QUADRATIC_KOCH = LSystem("F", ["F -> F+F-F-F+F"], name="quadratic Koch curve")
PLANT = LSystem("X", ["X -> F+[[X]-X]-F[-FX]+X", "F -> FF"], name="fractal plant")
TREE = LSystem("F", ["F -> F[+F][-F]"], name="fractal tree")
CANTOR = LSystem("A", ["A -> ABA", "B -> BBB"], actions={"A": "draw", "B": "move"}, name="Cantor set")


def count(strings, symbol):
    return int(np.sum(strings.sym == ord(symbol)))


@pytest.mark.parametrize("n", range(6))
def test_classic_string_lengths_and_segment_counts_follow_their_closed_forms(n):
    # Koch: each F becomes 8 symbols, 4 of them F
    s = KOCH.derive(n)
    assert s.lengths()[0] == 1 + 7 * (4 ** n - 1) // 3 and count(s, "F") == 4 ** n
    # quadratic Koch: 9 symbols, 5 F
    s = QUADRATIC_KOCH.derive(n)
    assert s.lengths()[0] == 1 + 2 * (5 ** n - 1) and count(s, "F") == 5 ** n
    # fractal tree: 9 symbols, 3 F
    s = TREE.derive(n)
    assert s.lengths()[0] == 1 + 4 * (3 ** n - 1) and count(s, "F") == 3 ** n
    # fractal plant: X_n = 4^n, F_n = 3/2 (4^n − 2^n)
    s = PLANT.derive(n)
    assert count(s, "X") == 4 ** n and count(s, "F") == 3 * (4 ** n - 2 ** n) // 2
    # Cantor: 3^n symbols, 2^n of them A
    s = CANTOR.derive(n)
    assert s.lengths()[0] == 3 ** n and count(s, "A") == 2 ** n


@pytest.mark.parametrize("system, rules, n", [
    (KOCH, {"F": "F+F--F+F"}, 3), (QUADRATIC_KOCH, {"F": "F+F-F-F+F"}, 3),
    (PLANT, {"X": "F+[[X]-X]-F[-FX]+X", "F": "FF"}, 4), (TREE, {"F": "F[+F][-F]"}, 4),
    (CANTOR, {"A": "ABA", "B": "BBB"}, 5)])
def test_derived_strings_equal_the_naive_rewriter(system, rules, n):
    assert system.derive(n).text() == rewrite_text(system.axiom, rules, n)


def test_thesis_typography_is_read_as_abop_writes_it():
    assert LSystem("F", ["F → F+F−−F+F"]).derive(2).text() == KOCH.derive(2).text()


@pytest.mark.parametrize("system, angle, n", [(KOCH, 60.0, 3), (QUADRATIC_KOCH, 90.0, 3), (PLANT, 25.0, 3),
                                               (TREE, 25.0, 3)])
def test_turtle_segments_equal_the_naive_plane_turtle(system, angle, n):
    strings = system.derive(n)
    g = interpret_many(strings, step=1.0, angle_deg=angle, frame=PLANAR)
    expected = np.array(turtle_2d(strings.text(), angle))
    assert g.seg_start.shape == (len(expected), 3)
    np.testing.assert_allclose(g.seg_start[:, :2], expected[:, 0], atol=1e-9)
    np.testing.assert_allclose(g.seg_end[:, :2], expected[:, 1], atol=1e-9)
    assert np.all(g.seg_start[:, 2] == 0)


@pytest.mark.parametrize("system, angle", [(KOCH, 60.0), (QUADRATIC_KOCH, 90.0)])
def test_koch_curves_span_three_to_the_n_steps(system, angle):
    for n in range(5):
        g = interpret_many(system.derive(n), step=1.0, angle_deg=angle, frame=PLANAR)
        np.testing.assert_allclose(g.seg_end[-1], [3.0 ** n, 0.0, 0.0], atol=1e-7)


def test_cantor_set_draws_the_middle_thirds_removed():
    n = 4
    g = interpret_many(CANTOR.derive(n), step=1.0, angle_deg=0.0, frame=PLANAR)
    intervals = [(0, 3 ** n)]
    for _ in range(n):
        intervals = [piece for a, b in intervals for piece in ((a, a + (b - a) // 3), (b - (b - a) // 3, b))]
    drawn = sorted(int(round(x)) for x in g.seg_start[:, 0])
    assert drawn == sorted(a for a, _ in intervals)


def test_parametric_productions_evaluate_conditions_and_parameters():
    s = LSystem("A(8)", ["A(l) : l >= 1 -> F(l) A(l / 2)", "A(l) : l < 1 -> L"]).derive(6)
    assert s.text() == "F(8)F(4)F(2)F(1)L"
    g = interpret_many(s, step=1.0, angle_deg=0.0, frame=UPRIGHT)
    np.testing.assert_allclose(g.seg_end[-1], [0, 0, 15])          # 8 + 4 + 2 + 1 straight up
    np.testing.assert_allclose(g.leaf_pos[0], [0, 0, 15])


def test_functions_constants_and_chained_comparisons():
    s = LSystem("A(2, 3)", ["A(x, y) : 1 < x < 3 and not y == 2 -> B(max(x, y) + k, sqrt(16), x ** 2)"],
                constants={"k": 0.5}).derive(1)
    assert s.text() == "B(3.5,4,4)"


def test_stochastic_choice_follows_the_weights_and_the_seed():
    system = LSystem("X" * 8000, ["X -(1)-> a", "X -(3)-> b"])
    s = system.derive(1, seed=11)
    share_b = count(s, "b") / 8000
    assert abs(share_b - 0.75) < 0.02
    assert s.text() == system.derive(1, seed=11).text()
    assert s.text() != system.derive(1, seed=12).text()


def test_rand_gives_the_uniform_perturbation_of_eq_8():
    s = LSystem("X" * 5000, ["X -> +(40 + 10 * rand())"]).derive(1, seed=3)
    assert np.all(s.npar == 1)
    angles = s.par                  # one parameter per module, end to end
    assert angles.min() >= 30 and angles.max() < 50
    assert abs(angles.mean() - 40) < 0.5 and abs(angles.std() - 10 / math.sqrt(3)) < 0.2


def test_many_plants_at_once_equal_each_alone_for_one_and_two_threads():
    systems = [PLANT, TREE, LSystem("F", ["F -(1)-> F[+F]F", "F -(1)-> F[-F]F"])]
    grammar, iterations, seeds = [0, 1, 2, 2], [4, 3, 5, 5], [1, 2, 3, 4]

    def run():
        return derive_many(systems, grammar, iterations, seeds)

    one, two = with_threads(1, run), with_threads(2, run)
    assert np.array_equal(one.sym, two.sym) and np.array_equal(one.par, two.par)
    for p in range(4):
        alone = systems[grammar[p]].derive(iterations[p], seed=seeds[p])
        assert one.text(p) == alone.text()
    assert one.text(2) != one.text(3)          # the seeds differ


def test_strings_take_one_byte_a_symbol_and_room_only_for_parameters_given():
    s = LSystem("A(1)", ["A(x) -> F(x)[+(30)A(x / 2)]-A(x / 2)"]).derive(3)
    assert s.sym.dtype == np.uint8 and s.npar.dtype == np.int8
    assert s.par.shape == (int(s.npar.sum()),) and s.par_offsets.tolist() == [0, s.par.size]
    # each module's parameters follow the previous module's: F(1) … first, then +(30), A(0.5) …
    assert s.par[:3].tolist() == [1.0, 30.0, 0.5] and s.text().startswith("F(1)[+(30)F(0.5)")


def test_a_run_of_plants_alone_reads_as_the_whole():
    systems = [PLANT, LSystem("A(2)", ["A(x) -> F(x)[&(20)A(x * 0.6)]/(90)A(x * 0.8)"]), TREE]
    grammar, iterations, seeds = [0, 1, 2, 1], [3, 4, 3, 5], [1, 2, 3, 4]
    whole = derive_many(systems, grammar, iterations, seeds)
    part = whole.plants(1, 3)
    assert [part.text(p) for p in range(2)] == [whole.text(1), whole.text(2)]
    g_whole = interpret_many(whole, step=1.0, angle_deg=25.0)
    g_part = interpret_many(part, step=1.0, angle_deg=25.0)
    a, b = g_whole.seg_offsets[1], g_whole.seg_offsets[3]
    assert np.array_equal(g_part.seg_start, g_whole.seg_start[a:b])
    assert np.array_equal(g_part.seg_parent, g_whole.seg_parent[a:b])


def test_systems_packed_one_at_a_time_derive_as_a_list_does():
    systems = [PLANT, TREE, LSystem("F", ["F -(1)-> F[+F]F", "F -(1)-> F[-F]F"])]
    grammar, iterations, seeds = [2, 0, 1, 2], [4, 3, 3, 5], [1, 2, 3, 4]
    packed = derive_many(pack(s for s in systems), grammar, iterations, seeds)
    listed = derive_many(systems, grammar, iterations, seeds)
    assert all(packed.text(p) == listed.text(p) for p in range(4))


def test_three_d_turtle_symbols():
    g = interpret_many(LSystem("F&F", []).derive(0), step=1.0, angle_deg=90.0)
    np.testing.assert_allclose(g.seg_end[1], [0, -1, 1], atol=1e-12)    # pitched down: horizontal
    g = interpret_many(LSystem("F|F", []).derive(0), step=1.0, angle_deg=90.0)
    np.testing.assert_allclose(g.seg_end[1], [0, 0, 0], atol=1e-12)     # turned around
    # UPRIGHT frame: H = +z, L = +x, U = +y. + turns H towards L, & towards −U (ABOP's "down")
    g = interpret_many(LSystem("+(90)F", []).derive(0), step=1.0, angle_deg=0.0)
    np.testing.assert_allclose(g.seg_end[0], [1, 0, 0], atol=1e-12)
    g = interpret_many(LSystem("&(90)F", []).derive(0), step=1.0, angle_deg=0.0)
    np.testing.assert_allclose(g.seg_end[0], [0, -1, 0], atol=1e-12)
    # \ rolls L towards −U, / towards +U; a yaw after the roll shows where L went
    g = interpret_many(LSystem("\\(90)+(90)F", []).derive(0), step=1.0, angle_deg=0.0)
    np.testing.assert_allclose(g.seg_end[0], [0, -1, 0], atol=1e-12)
    g = interpret_many(LSystem("/(90)+(90)F", []).derive(0), step=1.0, angle_deg=0.0)
    np.testing.assert_allclose(g.seg_end[0], [0, 1, 0], atol=1e-12)
    g = interpret_many(LSystem("!(0.5)F!F[+F]F", []).derive(0), step=1.0, angle_deg=30.0, width_factor=0.5)
    assert g.seg_width.tolist() == [0.5, 0.25, 0.25, 0.25]
    assert g.seg_order.tolist() == [0, 0, 1, 0] and g.seg_depth.tolist() == [1, 2, 3, 3]
    assert g.seg_parent.tolist() == [-1, 0, 1, 1]


def test_vertical_roll_levels_the_left_vector():
    g = interpret_many(LSystem("&(30)/(40)$F(1)L", []).derive(0), step=1.0, angle_deg=0.0)
    up = g.leaf_up[0]
    heading = g.leaf_dir[0]
    left = np.cross(up, heading)
    assert abs(left[2]) < 1e-12 and abs(np.dot(up, heading)) < 1e-12


def test_pipe_model_keeps_cross_sections():
    from fractscape.kernels.turtle import pipe_radii

    g = interpret_many(TREE.derive(3), step=1.0, angle_deg=25.0)
    radius = np.empty(len(g.seg_start))
    pipe_radii(g.seg_offsets, g.seg_parent, np.array([0.01]), radius)
    children = {}
    for k, parent in enumerate(g.seg_parent):
        children.setdefault(int(parent), []).append(k)
    for parent, kids in children.items():
        if parent >= 0:
            assert math.isclose(radius[parent] ** 2, sum(radius[k] ** 2 for k in kids), rel_tol=1e-12)
    tips = sum(1 for k in range(len(radius)) if k not in children)
    assert math.isclose(radius[0], 0.01 * math.sqrt(tips), rel_tol=1e-12)


def test_symbol_cap_names_the_system_and_iteration():
    with pytest.raises(LSystemError, match=r"fractal plant: the L-systems grow to [\d,]+ symbols at iteration 6 "
                                           r"\([\d,]+ of them from fractal plant\), more than max_symbols = 20,000"):
        PLANT.derive(8, max_symbols=20_000)
    # many plants: the system contributing most is named
    with pytest.raises(LSystemError, match=r"^fractal plant: .* of them from fractal plant"):
        derive_many([TREE, PLANT], [0, 1, 0], [4, 8, 4], [1, 2, 3], max_symbols=20_000)


@pytest.mark.parametrize("production, message", [
    ("F", "expected 'predecessor -> successor'"),
    ("FG -> F", "the predecessor must be one module"),
    ("A(x) -> F(y)", "unknown name 'y'"),
    ("A(x) -> F(x +)", "cannot read the expression"),
    ("A(x) -> F(x.real)", "is not an arithmetic expression"),
    ("A(x) -> F(foo(x))", "unknown function foo()"),
    ("A(x, x) -> F", "repeated formal parameter"),
    ("A -(0)-> F", "must be positive"),
    ("A -> F(1", "unclosed '('"),
])
def test_grammar_errors_say_what_is_wrong(production, message):
    with pytest.raises(LSystemError, match=re.escape(message)):
        LSystem("A", [production], name="oak")


import re  # noqa: E402


def test_weights_may_be_expressions_of_constants():
    s = LSystem("X" * 6000, ["X -(1/3)-> a", "X -(w)-> b"], constants={"w": 2 / 3}).derive(1, seed=5)
    assert abs(count(s, "b") / 6000 - 2 / 3) < 0.02


def test_the_first_matching_deterministic_production_applies():
    s = LSystem("A(1)" * 8, ["A(x) : x > 0.5 -> C", "A(x) : x > 0 -> B"]).derive(1)
    assert s.text() == "C" * 8
    s = LSystem("A(1)" * 8, ["A(x) : x > 0 -> B", "A(x) : x > 0.5 -> C"]).derive(1)
    assert s.text() == "B" * 8
    # a stochastic group that matches first draws only among its own members
    s = LSystem("A" * 4000, ["A -(1)-> B", "A -(1)-> C", "A -> D"]).derive(1, seed=2)
    assert count(s, "D") == 0 and abs(count(s, "B") / 4000 - 0.5) < 0.03


@pytest.mark.parametrize("axiom", ["A(1/0)", "A(sqrt(-1))", "A(10**400)"])
def test_axiom_parameters_that_cannot_be_evaluated_are_grammar_errors(axiom):
    with pytest.raises(LSystemError, match="cannot evaluate the axiom parameter"):
        LSystem(axiom, [], name="oak")
