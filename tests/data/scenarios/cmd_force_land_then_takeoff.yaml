# Force-land in the first mission; the vehicle lands, charges and waits until told to fly again.
scenario: cmd-force-land-then-takeoff
commands:
  - {at_s: 40, command: force_land}
  - {at_s: 400, command: force_takeoff}
