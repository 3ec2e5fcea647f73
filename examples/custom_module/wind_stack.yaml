# Roost's stack plus the wind estimator plugin (README.md). `extends:` takes the whole stack
# schedule (found in Roost's data directory wherever this file is) and adds to it.
extends: schedules/roost_stack.yaml
schedule: roost_stack_with_wind
description: the Roost stack and the example.wind plugin module
plugins:
  - libroost_wind.so   # found in $ROOST_PLUGIN_PATH (or <prefix>/lib/roost/plugins)
instances:
  - {name: wind, module: example.wind, rate_hz: 20, params: {drag_per_s: 0.4, tau_s: 4.0}}
connections:
  - {from: estimator.nav, to: wind.nav}
log:
  record:
    - {channel: wind.wind, every_ticks: 1}
