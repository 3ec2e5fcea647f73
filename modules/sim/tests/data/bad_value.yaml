scenario: bad
faults:
  - type: motor_efficiency
    start_s: 5
    motor: 7
    factor: 0.5
