"""fmpy's masters over the two FMUs of the default scenario, timed per communication step.

Modes (one JSON line on stdout with the wall time of the stepping loop):

  gs   PLANT CONTROLLER H STOP   fmpy.fmi2.FMU2Slave, Gauss-Seidel like cosim-runner: plant step,
                                 11 plant outputs into the controller, controller step, u back;
                                 the initial exchange in initialization mode.
  ssp  SSP H STOP                fmpy.ssp.simulate_ssp (Jacobi: every FMU steps on the previous
                                 point's connector values, which all start at 0), parameters
                                 passed as parameter_set= since ParameterBindings are not applied.
  make-ssp PLANT CONTROLLER SSP  write the .ssp (SystemStructure.ssd + both FMUs) for `ssp`.
"""

import json
import os
import shutil
import sys
import tempfile
import time
import types
import zipfile

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

MEASURED = ["theta", "theta_dot", "q[1]", "q[2]", "q[3]", "q[4]",
            "q_dot[1]", "q_dot[2]", "q_dot[3]", "q_dot[4]", "w_tip"]

# The default scenario "bump-disturbance-fuzzy" (cosim-runner/src/scenario/builtin.rs).
PLANT_PARAMETERS = {"theta_start": 0.01, "n_modes": 1, "disturbance": 1}
CONTROLLER_PARAMETERS = {"law": 0, "fuzzy": True, "trajectory": 0}


def open_slave(fmu, name):
    md = read_model_description(fmu, validate=False)
    unzipped = extract(fmu)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    variables = {v.name: v for v in md.modelVariables}
    return slave, variables, unzipped


def set_parameter(slave, variable, value):
    vr = [variable.valueReference]
    if variable.type == "Real":
        slave.setReal(vr, [float(value)])
    elif variable.type == "Boolean":
        slave.setBoolean(vr, [bool(value)])
    else:
        slave.setInteger(vr, [int(value)])


def gauss_seidel(plant_fmu, controller_fmu, h, stop):
    plant, pv, plant_dir = open_slave(plant_fmu, "plant")
    controller, cv, controller_dir = open_slave(controller_fmu, "controller")
    out_vrs = [pv[n].valueReference for n in MEASURED]
    in_vrs = [cv[n].valueReference for n in MEASURED]
    u_out, u_in = [cv["u"].valueReference], [pv["u"].valueReference]
    for slave, variables, parameters in ((plant, pv, PLANT_PARAMETERS),
                                         (controller, cv, CONTROLLER_PARAMETERS)):
        slave.instantiate()
        for name, value in parameters.items():
            set_parameter(slave, variables[name], value)
        slave.setupExperiment(startTime=0.0, stopTime=stop)
        slave.enterInitializationMode()
    controller.setReal(in_vrs, plant.getReal(out_vrs))
    plant.setReal(u_in, controller.getReal(u_out))
    plant.exitInitializationMode()
    controller.exitInitializationMode()
    steps = int(round(stop / h))
    started = time.perf_counter()
    for k in range(steps):
        tc = k * h
        plant.doStep(currentCommunicationPoint=tc, communicationStepSize=h)
        controller.setReal(in_vrs, plant.getReal(out_vrs))
        controller.doStep(currentCommunicationPoint=tc, communicationStepSize=h)
        plant.setReal(u_in, controller.getReal(u_out))
    elapsed = time.perf_counter() - started
    theta = plant.getReal([pv["theta"].valueReference])[0]
    for slave in (plant, controller):
        slave.terminate()
        slave.freeInstance()
    shutil.rmtree(plant_dir, ignore_errors=True)
    shutil.rmtree(controller_dir, ignore_errors=True)
    return {"steps": steps, "seconds": elapsed, "theta_end": theta}


def connectors(fmu):
    md = read_model_description(fmu, validate=False)
    lines = []
    for v in md.modelVariables:
        if v.causality in ("input", "output") and v.type == "Real":
            lines.append(f'<ssd:Connector name="{v.name}" kind="{v.causality}"><ssc:Real/></ssd:Connector>')
    return "\n".join(lines)


def make_ssp(plant_fmu, controller_fmu, ssp):
    links = [("plant", n, "controller", n) for n in MEASURED] + [("controller", "u", "plant", "u")]
    connections = "\n".join(
        f'<ssd:Connection startElement="{a}" startConnector="{b}" endElement="{c}" endConnector="{d}"/>'
        for a, b, c, d in links)
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="bench">
<ssd:System name="loop">
<ssd:Elements>
<ssd:Component name="plant" source="resources/FlexibleLink.fmu" type="application/x-fmu-sharedlibrary">
<ssd:Connectors>
{connectors(plant_fmu)}
</ssd:Connectors>
</ssd:Component>
<ssd:Component name="controller" source="resources/FuzzyTSMC.fmu" type="application/x-fmu-sharedlibrary">
<ssd:Connectors>
{connectors(controller_fmu)}
</ssd:Connectors>
</ssd:Component>
</ssd:Elements>
<ssd:Connections>
{connections}
</ssd:Connections>
</ssd:System>
</ssd:SystemStructureDescription>
"""
    with zipfile.ZipFile(ssp, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(plant_fmu, "resources/FlexibleLink.fmu")
        z.write(controller_fmu, "resources/FuzzyTSMC.fmu")


def parameter_set():
    parameters = [types.SimpleNamespace(name=f"plant.{k}", value=v)
                  for k, v in PLANT_PARAMETERS.items()]
    parameters += [types.SimpleNamespace(name=f"controller.{k}", value=float(v))
                   for k, v in CONTROLLER_PARAMETERS.items()]
    return types.SimpleNamespace(parameters=parameters)


def jacobi_ssp(ssp, h, stop):
    from fmpy.ssp.simulation import simulate_ssp
    started = time.perf_counter()
    result = simulate_ssp(ssp, stop_time=stop, step_size=h, parameter_set=parameter_set())
    elapsed = time.perf_counter() - started
    return {"steps": int(round(stop / h)), "seconds": elapsed, "rows": len(result)}


def main(argv):
    mode = argv[1]
    if mode == "gs":
        result = gauss_seidel(argv[2], argv[3], float(argv[4]), float(argv[5]))
    elif mode == "ssp":
        result = jacobi_ssp(argv[2], float(argv[3]), float(argv[4]))
    elif mode == "make-ssp":
        make_ssp(argv[2], argv[3], argv[4])
        result = {"ssp": argv[4]}
    else:
        raise SystemExit(f"fmpy_loop.py: unknown mode {mode!r}")
    print(json.dumps(result))


if __name__ == "__main__":
    main(sys.argv)
