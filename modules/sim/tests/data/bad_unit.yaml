scenario: bad
faults:
  - {type: battery_sag, start_s: 5, extra_resistance_ohm: 50 mohm}
