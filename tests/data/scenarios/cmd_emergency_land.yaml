# Emergency landing on command: descend in place, stop, raise the alert.
scenario: cmd-emergency-land
commands:
  - {at_s: 50, command: emergency_land}
