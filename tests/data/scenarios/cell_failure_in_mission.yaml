# One cell of the pack shorts in the first mission: critical battery, emergency landing in place.
scenario: cell-failure-in-mission
faults:
  - {type: cell_failure, start_s: 45}
