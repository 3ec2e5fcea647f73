# remove: names an instance the base does not have: refused with this file's line.
extends: ../../../schedules/roost_stack.yaml
schedule: bad_remove
remove:
  instances: [atitude]
