import pytest

from bondlift import BondGraph
from bondlift.errors import ExpressionError, ModelError, UnitError


def msd() -> BondGraph:
    bg = BondGraph("msd")
    bg.parameter("m", "2 kg")
    bg.parameter("k", "50 N/m")
    bg.add("force", "Se", effort="10")
    bg.add("j", "1")
    bg.add("mass", "I", inertia="m")
    bg.add("spring", "C", stiffness="k")
    bg.connect("force", "j")
    bg.connect("j", "mass")
    bg.connect("j", "spring")
    return bg


def test_units_are_converted_to_si():
    bg = BondGraph("u")
    bg.parameter("L", "0.5 mH")
    bg.parameter("lead", "10 mm")
    assert bg.parameters["L"] == pytest.approx(5e-4)
    assert bg.parameters["lead"] == pytest.approx(0.01)


def test_parameter_expression_is_not_taken_for_units():
    bg = BondGraph("u")
    with pytest.raises(UnitError):
        bg.parameter("w", "m*g")  # would be metre*gram to pint


def test_quantity_in_a_law_is_a_number():
    bg = BondGraph("u")
    bg.add("coil", "I", inertia="0.5 mH")
    assert float(bg.elements["coil"].laws["inertia"]) == pytest.approx(5e-4)


@pytest.mark.parametrize("kind, laws, message", [
    ("Q", {}, "unknown element type 'Q'"),
    ("I", {"mass": 1}, "I has no attribute 'mass'"),
    ("I", {}, "needs exactly one of inertia, flow"),
    ("C", {"stiffness": 1, "compliance": 1}, "needs exactly one"),
    ("1", {"modulus": 2}, "takes no attributes"),
])
def test_bad_elements(kind, laws, message):
    with pytest.raises(ModelError, match=message):
        BondGraph("g").add("x", kind, **laws)


def test_duplicate_and_reserved_names():
    bg = msd()
    with pytest.raises(ModelError, match="already used"):
        bg.add("mass", "R", resistance=1)
    with pytest.raises(ModelError, match="reserved"):
        bg.parameter("t", 1.0)
    with pytest.raises(ModelError, match="not a valid name"):
        bg.add("2x", "1")


def test_validation_names_unknown_element_in_bond():
    bg = msd()
    bg.connect("j", "damper")
    with pytest.raises(ModelError, match="unknown element 'damper'"):
        bg.validate()


def test_validation_missing_parameter_names_element():
    bg = msd()
    bg.add("damper", "R", resistance="c")
    bg.connect("j", "damper")
    with pytest.raises(ModelError, match="element 'damper', resistance: unknown name 'c'"):
        bg.validate()


def test_validation_counts_bonds_of_one_ports_and_two_ports():
    bg = msd()
    bg.add("lonely", "R", resistance=1)
    with pytest.raises(ModelError, match="'lonely'.*exactly one bond, found 0"):
        bg.validate()
    bg = msd()
    bg.add("tf", "TF", modulus=2)
    bg.connect("j", "tf")
    with pytest.raises(ModelError, match="'tf'.*one pointing in.*1 in, 0 out"):
        bg.validate()


def test_unmodulated_elements_take_parameters_only():
    bg = msd()
    bg.add("tf", "TF", modulus="spring.q")
    bg.add("load", "R", resistance=1)
    bg.connect("j", "tf")
    bg.connect("tf", "load")
    with pytest.raises(ModelError, match="use the modulated element"):
        bg.validate()


def test_components_flatten_with_prefixed_names_and_overrides():
    cell = BondGraph("cell")
    cell.parameter("k", 1.0)
    cell.add("j", "1")
    cell.add("spring", "C", stiffness="k")
    cell.connect("j", "spring")
    cell.signal("force", "spring.e")
    cell.expose("port", "j")
    bg = msd()
    bg.instantiate("a", cell, parameters={"k": 3.0})
    bg.instantiate("b", cell, parameters={"k": "2*k"})
    bg.connect("j", "a.port")
    bg.connect("j", "b.port")
    flat = bg.validate()
    assert flat.parameters["a.k"] == 3.0
    assert "b.k" not in flat.parameters  # replaced by the parent's expression
    assert str(flat.elements["b.spring"].laws["stiffness"]) == "2*k"
    assert str(flat.signals["a.force"]) == "a.spring.e"
    assert any(b.head == "a.j" for b in flat.bonds)


def test_component_errors_name_the_instance():
    cell = BondGraph("cell")
    cell.add("j", "1")
    cell.expose("port", "j")
    cell.declare_input("u")
    bg = msd()
    with pytest.raises(ModelError, match="input 'u' of 'cell' is not bound"):
        bg.instantiate("a", cell)
    with pytest.raises(ModelError, match="has no parameter 'zz'"):
        bg.instantiate("a", cell, parameters={"zz": 1}, inputs={"u": 1})
    bg.instantiate("a", cell, inputs={"u": "t"})
    bg.connect("j", "a.nope")
    with pytest.raises(ModelError, match="has no port 'nope'"):
        bg.validate()


def test_initial_values_only_for_storage():
    bg = msd()
    bg.set_initial("j", 1.0)
    with pytest.raises(ModelError, match="initial"):
        bg.validate()


def test_bad_expression_in_signal_is_located():
    with pytest.raises(ExpressionError, match="signal 's'"):
        BondGraph("g").signal("s", "1 +* 2")


def test_parameter_bounds_are_checked_at_build_and_at_run_time():
    from bondlift import compile_system, derive_equations, simulate
    from bondlift.library.planar import revolute_joint

    with pytest.raises(ModelError, match="parameter 'k': must be > 0"):
        BondGraph("b").parameter("k", -1.0, minimum=0)
    bg = msd()
    bg.instantiate("pin", revolute_joint(1e3, 1.0))
    bg.connect("j", "pin.first_x")
    bg.connect("j", "pin.first_y")
    with pytest.raises(ModelError, match="instance 'p2', parameter 'stiffness': must be > 0"):
        bg.instantiate("p2", revolute_joint(1e3), parameters={"stiffness": -5})
    model = compile_system(derive_equations(bg))
    with pytest.raises(ModelError, match="parameter 'pin.stiffness': must be > 0, got -5"):
        simulate(model, 1.0, 0.1, parameters={"pin.stiffness": -5.0})
    with pytest.raises(ModelError, match="parameter 'pin.damping': must be >= 0"):
        simulate(model, 1.0, 0.1, parameters={"pin.damping": -1.0})


def test_a_parameter_declared_with_units_takes_values_of_that_dimension_only():
    from bondlift import compile_system, derive_equations, simulate

    bg = msd()
    assert bg.units == {"m": "kg", "k": "N/m"}
    model = compile_system(derive_equations(bg))
    with pytest.raises(UnitError, match=r"parameter 'k': '80 kg' has units of \[mass\], "
                                        r"expected N/m"):
        simulate(model, 0.1, 0.05, parameters={"k": "80 kg"})
    # the same quantity in other units, and plain numbers (SI), are taken
    vector = model.parameter_vector({"k": "0.08 kN/m", "m": 3})
    assert vector[model.parameter_names.index("k")] == pytest.approx(80.0)
    assert vector[model.parameter_names.index("m")] == 3.0


def test_a_component_parameter_keeps_its_units_through_instances_and_flattening():
    cell = BondGraph("cell")
    cell.parameter("k", "1 N/m")
    cell.parameter("free", 2.0)  # declared without units: any quantity text is taken
    cell.add("j", "1")
    cell.add("spring", "C", stiffness="k*free")
    cell.connect("j", "spring")
    cell.expose("port", "j")
    bg = msd()
    with pytest.raises(UnitError, match=r"instance 'a' of 'cell', k: '3 m' has units of "
                                        r"\[length\], expected N/m"):
        bg.instantiate("a", cell, parameters={"k": "3 m"})
    bg.instantiate("a", cell, parameters={"k": "3 kN/m", "free": "2 m"})
    bg.instantiate("b", cell)
    bg.connect("j", "a.port")
    bg.connect("j", "b.port")
    flat = bg.validate()
    assert flat.parameters["a.k"] == 3000.0
    assert flat.units == {"m": "kg", "k": "N/m", "a.k": "N/m", "b.k": "N/m"}
