# The vehicle's own drivers (issue 21): what runs on the vehicle computer beside the stack and is
# neither the stack nor the world. It is stepped after the world (or the HIL link) at each tick,
# before the stack, so a simulator holds no vehicle database: `roost world serve` runs the world
# alone, and `roost run --mavlink` runs these drivers in the stack's process.
# Inputs come from the stack's output sinks or, for what a vehicle's own sensors would bring
# (the payload camera's images, and the scenario's scripted operator commands), from the world's
# outputs, bound by name and type. Outputs enter the stack's input boundary, where its log
# records them: a replay needs neither the databases nor the base station.
schedule: vehicle_drivers
description: Onboard home store, payload store and base-station link.

groups:
  - {rate_hz: 20, phase: 4}   # the world's 20 Hz phase: the drivers step as they did inside it

inputs:
  - {name: home, type: roost.io.HomeRecord}              # stack: the take-off point, to store
  - {name: payload_trigger, type: roost.io.PayloadTrigger}  # stack: the metadata of each capture
  - {name: status, type: roost.autonomy.AutonomyStatus}  # stack: landed or flying (downlink while landed)
  - {name: payload, type: roost.io.ThermalImage}         # world: the payload camera's image per trigger
  - {name: scenario_command, type: roost.io.Command}     # world: the scenario's operator commands

outputs:
  - {name: home, from: home_store.home}     # to the stack: the stored home, once at start
  - {name: command, from: link.command}     # to the stack: the scenario's and the base station's commands

instances:
  - name: home_store       # the onboard database: roost sim puts it in the run directory
    module: io.home_store
    rate_hz: 20
    params: {path: ""}
  - name: link             # onboard payload store and base-station link; roost sim sets path
    module: link.onboard
    rate_hz: 20
    params: {path: ""}

connections:
  - {from: input.home, to: home_store.save}
  - {from: input.payload_trigger, to: link.trigger}
  - {from: input.payload, to: link.image}
  - {from: input.status, to: link.status}
  - {from: input.scenario_command, to: link.scenario_command}
