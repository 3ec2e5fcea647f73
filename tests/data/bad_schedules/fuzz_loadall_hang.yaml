,schedule:1000 {budget_rate_hz: budget_50}
inn YAML.
schedule: baa, modulgroups”r1š.controller, rat~_h'z: 50}
