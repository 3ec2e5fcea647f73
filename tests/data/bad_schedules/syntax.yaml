# Broken YAML.
schedule: bad
instances:
  - {name: a, module: [unclosed
