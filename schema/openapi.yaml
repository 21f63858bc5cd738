openapi: 3.1.0
info:
  title: fieldtune
  version: 0.1.0
paths: {}
