openapi: 3.1.0
info:
  title: motorgear
  version: 0.1.0
  description: |
    HTTP API of the motorgear service (issue 3): analysis and simulation jobs on a durable
    SQLite queue, assets, records and fault trends. No route is served yet: the diagnostics
    core and its command line came first. The analysis options the API will take are the
    CLI's flags in snake_case (`AnalysisOptions` in src/analysis/options.rs); a test will
    keep this file and the router in step once the router exists.
paths: {}
