# The 6-DoF world: what the flight stack flies in when no drivers are attached (DESIGN.md §6).
# Outputs marked "boundary" are what real drivers deliver; truth channels are for evaluation and
# logging only and must never be bound to a stack input. The vehicle's own drivers (home store,
# payload store and link) are not the world's: schedules/vehicle_drivers.yaml, with the stack.
schedule: world_6dof
description: Pelican-class vehicle, IMU, baro, magnetometer, GPS, battery and contact charger.

# The landing station, set once and shared by every module that needs it (YAML anchors).
defines:
  - &site_lat_deg 47.3769   # WGS84, the GPS origin (site frame: ENU at the landing point)
  - &site_lon_deg 8.5417
  - &site_alt_m 408.0       # ellipsoidal height
  - &pad_x_m 0.0            # landing point in the site frame
  - &pad_y_m 0.0
  - &pad_yaw_rad 0.0        # pad heading (tag bundle x axis), from east, counter-clockwise

groups:
  - {rate_hz: 1000, phase: 0}
  - {rate_hz: 60, phase: 3}
  - {rate_hz: 20, phase: 4}

inputs:    # values from the stack's output sinks
  - {name: motors, type: roost.io.MotorCommand}
  - {name: camera_control, type: roost.io.CameraControl}
  - {name: camera_window, type: roost.io.CameraWindow}   # readout window (vision), full frame if unset
  - {name: payload_trigger, type: roost.io.PayloadTrigger}
  - {name: status, type: roost.autonomy.AutonomyStatus}  # the sortie's phase, for phase-relative faults

outputs:
  - {name: imu, from: imu.imu}              # boundary, 1 kHz
  - {name: baro, from: baro.baro}           # boundary, 20 Hz
  - {name: mag, from: mag.mag}              # boundary, 60 Hz
  - {name: gps, from: gps.gps}              # boundary, 20 Hz fixes with 120 ms latency
  - {name: rotors, from: vehicle.rotors}    # boundary, 200 Hz ESC telemetry
  - {name: power, from: power.power}        # boundary, 20 Hz
  - {name: charger, from: power.charger}    # boundary, 20 Hz
  - {name: camera, from: camera.frame}      # boundary, 20 Hz while streaming
  - {name: payload, from: payload.image}    # to the vehicle's payload store (vehicle_drivers.yaml), one image per trigger
  - {name: scenario_command, from: faults.command}  # the scenario's operator commands, to the vehicle's base-station link
  - {name: truth, from: vehicle.truth}      # evaluation only
  - {name: power_truth, from: power.power_truth}  # evaluation only

instances:
  - name: faults           # first: every world module reads this tick's fault state
    module: sim.faults
    rate_hz: 1000
    params: {scenario: "", pad_W_m: [*pad_x_m, *pad_y_m, 0.0]}   # e.g. config/scenarios/gps_outage.yaml
  - name: vehicle
    module: sim.vehicle
    rate_hz: 1000
  - name: imu
    module: sim.imu
    rate_hz: 1000
  - name: gps
    module: sim.gps
    rate_hz: 1000
    params: {gps: {origin_lat_deg: *site_lat_deg, origin_lon_deg: *site_lon_deg, origin_alt_m: *site_alt_m}}
  - name: power
    module: sim.power
    rate_hz: 1000
    params: {pad_center_W_m: [*pad_x_m, *pad_y_m], pad_yaw_rad: *pad_yaw_rad}
  - name: mag
    module: sim.mag
    rate_hz: 60
    params: {pad_W_m: [*pad_x_m, *pad_y_m, 0.0]}
  - name: baro
    module: sim.baro
    rate_hz: 20
  - name: camera           # LET: exposed at its release, the frame delivered 40 ticks later (readout and transfer)
    module: sim.camera
    rate_hz: 20
    execution: let
    deadline_ticks: 40
    params: {pad_x_m: *pad_x_m, pad_y_m: *pad_y_m, pad_yaw_rad: *pad_yaw_rad}
  - name: payload
    module: sim.payload_camera
    rate_hz: 20

connections:
  - {from: input.motors, to: vehicle.motors}
  - {from: input.status, to: faults.status}     # the sortie's phase, for phase-relative faults
  - {from: vehicle.truth, to: faults.truth, delay: 1}
  - {from: faults.faults, to: vehicle.faults}
  - {from: faults.faults, to: imu.faults}
  - {from: faults.faults, to: gps.faults}
  - {from: faults.faults, to: power.faults}
  - {from: faults.faults, to: mag.faults}
  - {from: faults.faults, to: camera.faults}
  - {from: vehicle.truth, to: imu.truth}
  - {from: vehicle.truth, to: gps.truth}
  - {from: vehicle.truth, to: power.truth}
  - {from: vehicle.truth, to: mag.truth}
  - {from: vehicle.truth, to: baro.truth}
  - {from: vehicle.truth, to: camera.truth}
  - {from: input.camera_control, to: camera.control}
  - {from: input.camera_window, to: camera.window}
  - {from: vehicle.truth, to: payload.truth}
  - {from: input.payload_trigger, to: payload.trigger}
