# A parameter outside its valid range.
schedule: bad
instances:
  - name: sequencer
    module: hover1d.sequencer
    rate_hz: 20
    params:
      sorties: 2
      hover_altitude_m: -2
