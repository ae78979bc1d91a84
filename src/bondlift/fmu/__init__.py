"""Functional Mock-up Units (FMI 2.0, model exchange and co-simulation) of bondlift models.

:func:`export_fmu` writes one ``.fmu`` archive for a lift (a
:class:`~bondlift.scissor.spec.LiftSpec` or a prepared lift), a netlist, or an
:class:`~bondlift.fmu.interface.ExportedModel`:

- ``modelDescription.xml`` (:mod:`bondlift.fmu.description`): every parameter tunable
  with its unit and start value, the inputs, the outputs (a lift's ``timeseries.csv``
  columns), the states and their derivatives, unit definitions, the default experiment;
- ``binaries/linux64/<id>.so``: CasADi's C of the model (the exact formulation's linear
  solve included, :mod:`bondlift.fmu.functions`) and an FMI 2.0 wrapper in C
  (:mod:`bondlift.fmu.c_wrapper`) with a RODAS4 integrator for co-simulation, compiled
  with the machine's C compiler (:mod:`bondlift.fmu.build`);
- ``sources/``: the same C files, for importers that compile them on other platforms;
- ``documentation/index.html``: the variables with their units and meanings.

See docs/fmu.md for loading the FMU in FMPy, OpenModelica and Simulink.
"""

from __future__ import annotations

import hashlib
import uuid
from collections.abc import Sequence
from pathlib import Path

from bondlift.errors import ModelError
from bondlift.fmu.build import FmuError, compiled_library, pack, platform_folder
from bondlift.fmu.csource import c_sources, optimisation
from bondlift.fmu.description import bondlift_version, model_description
from bondlift.fmu.documentation import documentation_page
from bondlift.fmu.functions import model_functions
from bondlift.fmu.interface import Equilibrium, Experiment, ExportedModel
from bondlift.fmu.sources import lift_model, netlist_model
from bondlift.io.netlist import Netlist
from bondlift.numerics.linear import LinearInput
from bondlift.scissor.simulation import PreparedLift
from bondlift.scissor.spec import LiftSpec

__all__ = ["Equilibrium", "ExportedModel", "Experiment", "FmuError", "export_fmu",
           "exported_model", "lift_model", "netlist_model"]

FMI_VERSIONS = (2,)
"""FMI versions written; FMI 3.0 is refused (see docs/fmu.md)."""


def exported_model(model: LiftSpec | PreparedLift | Netlist | ExportedModel,
                   inputs: Sequence[LinearInput | str] = (),
                   outputs: Sequence[str] | None = None) -> ExportedModel:
    """What the FMU of ``model`` exposes.

    Parameters
    ----------
    model
        A lift, a prepared lift, a netlist, or an :class:`ExportedModel` (returned as is).
    inputs, outputs
        For a netlist: its inputs (parameters or rate perturbations) and outputs
        (default its ``outputs:``). A lift has its own (see :mod:`bondlift.fmu.sources`).

    Raises
    ------
    ModelError
        Inputs or outputs given for a lift, or a model of another kind.
    """
    if isinstance(model, ExportedModel):
        return model
    if isinstance(model, Netlist):
        return netlist_model(model, inputs, outputs)
    if isinstance(model, LiftSpec | PreparedLift):
        if inputs or outputs is not None:
            raise ModelError("a lift's FMU has the inputs and outputs of the lift (its "
                             "linearisation's inputs, its timeseries.csv columns); build an "
                             "ExportedModel from lift_model(...) to change them", "export_fmu")
        return lift_model(model)
    raise ModelError(f"cannot export a {type(model).__name__}; give a LiftSpec, a "
                     "PreparedLift, a Netlist or an ExportedModel", "export_fmu")


def export_fmu(model: LiftSpec | PreparedLift | Netlist | ExportedModel, path: str | Path, *,
               fmi_version: int = 2, inputs: Sequence[LinearInput | str] = (),
               outputs: Sequence[str] | None = None) -> Path:
    """Write the FMU of ``model`` (FMI 2.0, model exchange and co-simulation) at ``path``.

    Parameters
    ----------
    model
        A lift (:class:`~bondlift.scissor.spec.LiftSpec`, or prepared), a netlist, or an
        :class:`ExportedModel`.
    path
        The ``.fmu`` file to write (atomically).
    fmi_version
        2 (FMI 3.0 is not written).
    inputs, outputs
        A netlist's inputs and outputs (see :func:`exported_model`).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    FmuError
        No C compiler, a platform without an FMI binary folder, a failed build, or an FMI
        version other than 2.
    ModelError
        A model the FMU cannot represent (see :func:`exported_model`).
    """
    if fmi_version not in FMI_VERSIONS:
        raise FmuError(f"FMI {fmi_version} is not written; bondlift exports FMI 2.0 (model "
                       "exchange and co-simulation in one FMU): give fmi_version=2",
                       "fmi_version")
    exported = exported_model(model, inputs, outputs)
    folder, suffix = platform_folder()
    functions = model_functions(exported)
    draft = c_sources(exported, functions, "")
    digest = hashlib.sha256(repr(sorted(draft.items())).encode()).digest()
    guid = "{" + str(uuid.UUID(bytes=digest[:16])) + "}"
    sources = c_sources(exported, functions, guid)
    library = compiled_library(exported.identifier, sources, optimisation(functions))
    description = model_description(exported, functions, guid, tuple(sources))
    page = documentation_page(exported, functions, bondlift_version())
    return pack(path, description, library, folder, exported.identifier, suffix, sources,
                page)
