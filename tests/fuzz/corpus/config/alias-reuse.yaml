node:
  gate: &g
    namespaces: [a]
  consumer: *g
