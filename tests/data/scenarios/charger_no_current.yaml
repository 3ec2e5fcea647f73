# The pad makes contact but never delivers current (facts.md failure 10): lift off and land
# again, twice, then alert.
scenario: charger-no-current
faults:
  - {type: charger_no_current, start_s: 60}
