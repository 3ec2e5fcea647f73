# A connection in an extension to a port that does not exist: named with this file's line.
extends: ../../../schedules/roost_stack.yaml
schedule: bad_extension
connections:
  - {from: estimator.nav, to: nobody.nav}
