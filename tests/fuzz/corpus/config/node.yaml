node:
  name: n
  domain: 3
  gate:
    namespaces: [a, b]
  consumer: {namespace: a}
