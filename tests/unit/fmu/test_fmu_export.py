"""What an FMU declares (modelDescription.xml) and what export refuses."""

import zipfile
from importlib.resources import files
from xml.etree import ElementTree

import pytest

from bondlift.errors import BondliftError, ModelError
from bondlift.fmu import FmuError, export_fmu, exported_model
from bondlift.fmu.description import unit_exponents
from bondlift.io.netlist import load_netlist
from bondlift.library.registry import COMPONENTS
from bondlift.numerics import native

MSD = str(files("bondlift.examples") / "msd.yaml")


@pytest.fixture(scope="module")
def msd_description(tmp_path_factory):
    if native.compiler() is None:
        pytest.skip("no C compiler")
    netlist = load_netlist(MSD, COMPONENTS)
    path = export_fmu(netlist, tmp_path_factory.mktemp("fmu") / "msd.fmu",
                      inputs=["push=rate:mass.p", "stiffness_change=k"])
    with zipfile.ZipFile(path) as archive:
        names = archive.namelist()
        root = ElementTree.fromstring(archive.read("modelDescription.xml"))
    return names, root, path


def test_si_units_are_split_into_fmi_base_units():
    assert unit_exponents("N*m/A") == {"kg": 1, "m": 2, "s": -2, "A": -1}
    assert unit_exponents("rad/s") == {"s": -1, "rad": 1}
    assert unit_exponents("N*m*s/rad") == {"kg": 1, "m": 2, "s": -1, "rad": -1}
    assert unit_exponents("ohm") == {"kg": 1, "m": 2, "s": -3, "A": -2}
    assert unit_exponents("dimensionless") is None
    assert unit_exponents("mm") is None  # not coherent SI: bondlift's values are SI
    assert unit_exponents("no such unit") is None


def test_the_archive_holds_the_description_the_binary_and_the_sources(msd_description):
    names, root, _ = msd_description
    identifier = root.find("ModelExchange").get("modelIdentifier")
    assert identifier == root.find("CoSimulation").get("modelIdentifier") == "bondlift_msd"
    assert any(n.startswith("binaries/") and identifier in n for n in names)
    listed = {f.get("name") for f in root.find("CoSimulation/SourceFiles")}
    assert {f"sources/{n}" for n in listed} <= set(names)
    assert "documentation/index.html" in names
    assert root.get("fmiVersion") == "2.0"
    assert root.get("version") and root.get("generationTool").startswith("bondlift")


def test_parameters_inputs_states_and_derivatives_are_declared(msd_description):
    _, root, _ = msd_description
    variables = {v.get("name"): v for v in root.find("ModelVariables")}
    mass = variables["m"]
    assert (mass.get("causality"), mass.get("variability")) == ("parameter", "tunable")
    assert mass.find("Real").get("unit") == "kg" and float(mass.find("Real").get("start")) == 2
    assert variables["k"].find("Real").get("unit") == "N/m"
    for name in ("input.push", "input.stiffness_change"):
        assert variables[name].get("causality") == "input"
        assert float(variables[name].find("Real").get("start")) == 0.0
    order = list(variables)
    derivative = variables["der(mass.p)"].find("Real").get("derivative")
    assert order[int(derivative) - 1] == "mass.p"
    # spring.q is a state and an output of the netlist: one variable, causality output
    assert variables["spring.q"].get("causality") == "output"
    units = {u.get("name"): u.find("BaseUnit").attrib for u in root.find("UnitDefinitions")}
    assert units["kg"] == {"kg": "1"} and units["N/m"] == {"kg": "1", "s": "-2"}
    outputs = [order[int(u.get("index")) - 1] for u in root.find("ModelStructure/Outputs")]
    assert outputs == ["spring.q", "mass.f", "spring.e", "damper.power"]


def test_fmi_3_is_refused_with_a_message(tmp_path):
    netlist = load_netlist(MSD, COMPONENTS)
    with pytest.raises(FmuError, match="FMI 3 is not written"):
        export_fmu(netlist, tmp_path / "msd.fmu", fmi_version=3)
    assert not (tmp_path / "msd.fmu").exists()


def test_no_compiler_is_a_clear_error(tmp_path, monkeypatch):
    from bondlift.fmu import build

    monkeypatch.setattr(build, "compiler", lambda: None)
    with pytest.raises(BondliftError, match="no C compiler found"):
        export_fmu(load_netlist(MSD, COMPONENTS), tmp_path / "msd.fmu")


def test_unknown_inputs_and_outputs_name_what_to_do():
    netlist = load_netlist(MSD, COMPONENTS)
    with pytest.raises(ModelError, match="unknown output 'mass.x'"):
        exported_model(netlist, outputs=["mass.x"])
    with pytest.raises(ModelError, match="not an integrated state"):
        exported_model(netlist, inputs=["push=rate:mass.q"])
    with pytest.raises(ModelError, match="unknown parameter 'kk'"):
        exported_model(netlist, inputs=["kk"])


def test_a_saved_fmu_state_repeats_the_steps_after_it(msd_description, tmp_path):
    fmi2 = pytest.importorskip("fmpy.fmi2")
    import fmpy

    *_, path = msd_description
    description = fmpy.read_model_description(str(path))
    unzipped = fmpy.extract(str(path), unzipdir=str(tmp_path / "msd"))
    slave = fmi2.FMU2Slave(guid=description.guid, unzipDirectory=unzipped,
                           modelIdentifier=description.coSimulation.modelIdentifier,
                           instanceName="msd")
    reference = {v.name: v.valueReference for v in description.modelVariables}["spring.q"]
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()

    def steps(start, count=40, step=0.025):
        values = []
        for k in range(count):
            slave.doStep(currentCommunicationPoint=start + k * step, communicationStepSize=step)
            values.append(slave.getReal([reference])[0])
        return values

    steps(0.0)
    saved = slave.getFMUState()
    first = steps(1.0)
    slave.setFMUState(saved)
    assert steps(1.0) == first  # bit for bit: the integrator's step size is restored too
    restored = slave.deSerializeFMUstate(slave.serializeFMUstate(saved))
    slave.setFMUState(restored)
    assert steps(1.0) == first
    slave.freeFMUState(saved)
    slave.freeFMUState(restored)
    slave.terminate()
    slave.freeInstance()


def test_directional_derivatives_are_the_closed_form_jacobian(msd_description, tmp_path):
    fmi2 = pytest.importorskip("fmpy.fmi2")
    import fmpy

    *_, path = msd_description
    description = fmpy.read_model_description(str(path))
    reference = {v.name: v.valueReference for v in description.modelVariables}
    slave = fmi2.FMU2Slave(guid=description.guid,
                           unzipDirectory=fmpy.extract(str(path), str(tmp_path / "msd")),
                           modelIdentifier=description.coSimulation.modelIdentifier)
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()

    def derivative(unknown, known):
        return slave.getDirectionalDerivative([reference[unknown]], [reference[known]],
                                              [1.0])[0]

    m, k, c = 2.0, 50.0, 1.5  # p' = F + push - k q - c p/m, q' = p/m; e = k q; f = p/m
    assert derivative("der(mass.p)", "mass.p") == pytest.approx(-c / m, rel=1e-14)
    assert derivative("der(mass.p)", "spring.q") == pytest.approx(-k, rel=1e-14)
    assert derivative("der(spring.q)", "mass.p") == pytest.approx(1 / m, rel=1e-14)
    assert derivative("der(spring.q)", "spring.q") == 0.0
    assert derivative("der(mass.p)", "input.push") == 1.0
    assert derivative("spring.e", "spring.q") == pytest.approx(k, rel=1e-14)
    assert derivative("mass.f", "mass.p") == pytest.approx(1 / m, rel=1e-14)
    slave.terminate()
    slave.freeInstance()
