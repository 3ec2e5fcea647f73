# A plugin that is nowhere to be found.
extends: ../../../schedules/roost_stack.yaml
schedule: bad_plugin
plugins:
  - libroost_no_such_plugin.so
