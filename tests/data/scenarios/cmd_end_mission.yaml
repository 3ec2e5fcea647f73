# End the campaign from the air: land on the pad and stay there, done.
scenario: cmd-end-mission
commands:
  - {at_s: 40, command: end_mission}
