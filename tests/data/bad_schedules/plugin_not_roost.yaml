# A shared library that is not a Roost plugin (the C library's zlib).
extends: ../../../schedules/roost_stack.yaml
schedule: bad_plugin
plugins:
  - /usr/lib/x86_64-linux-gnu/libz.so.1
