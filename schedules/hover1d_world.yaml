# The hover1d world: what the stack flies in when no drivers are attached.
schedule: hover1d_world
description: Vertical rigid body with motor lag and ground contact, accelerometer, altimeter.

groups:
  - {rate_hz: 1000, phase: 0}
  - {rate_hz: 20, phase: 4}

inputs:    # actuator values from the stack's output sinks
  - {name: thrust, type: roost.hover1d.ThrustCmd}

outputs:   # sensor values delivered through the stack's input boundary
  - {name: accel, from: plant.accel}
  - {name: altimeter, from: altimeter.altimeter}
  - {name: truth, from: plant.truth}

instances:
  - name: plant
    module: hover1d.plant
    rate_hz: 1000
  - name: altimeter
    module: hover1d.altimeter
    rate_hz: 20

connections:
  - {from: input.thrust, to: plant.thrust}
  - {from: plant.truth, to: altimeter.truth}
