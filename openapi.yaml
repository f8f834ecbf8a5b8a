openapi: 3.1.0
info:
  title: motorgear
  version: 0.1.0
  description: |
    Motor-gear vibration diagnostics as a service. Uploaded rig records (CSV) are analysed by
    jobs on a durable queue (embedded SQLite, or PostgreSQL shared by several API and worker
    processes): angular-synchronous averaging, gear condition indicators,
    spectra with labelled peaks. Records belong to assets, and an asset's fault trend gives
    each indicator over its records with the IRatio (paper eq 14) against the records marked
    as baseline.

    Auth: when `MOTORGEAR_TOKENS="write:SECRET,read:SECRET"` is set, every route except
    `/healthz`, `/readyz` and `/openapi.yaml` needs `Authorization: Bearer <token>`. A read
    token allows GET; POST, PATCH and DELETE need a write token. Without tokens the server
    accepts every request but listens on loopback only.

    The query parameters of an upload are the flags of `motorgear analyze` in snake_case
    (`--period-samples 2151` becomes `period_samples=2151`), with the same defaults.

    Simulations (`POST /v1/simulations`, as `motorgear simulate`) run a scenario of the
    lateral-torsional stage model as a job, keep its time series as CSV and analyse it like
    an upload; attached to an asset, the simulated record joins the asset's trend.
    `GET /v1/mesh-stiffness` (as `motorgear mesh-stiffness`) gives a mesh's time-varying
    stiffness. Units are SI, named in the field names (`_m`, `_hz`, `_n_per_m`, ...).

    Every error is an RFC 9457 problem document (`application/problem+json`).

    Limits that protect what the server holds (flags of `motorgear serve`): a request's
    headers must arrive within `--header-timeout-seconds` (20 s; also the idle limit of a
    kept-alive connection), a read or write may stall at most `--idle-timeout-seconds`
    (60 s), a body must keep `--min-upload-rate` (16 KiB/s) after
    `--body-timeout-seconds` (30 s; else 408); beyond `--max-connections` (1024) a new
    connection is answered 503 with `Retry-After` at once. Submissions are refused before
    their body is read when the queue holds `--max-queued-jobs` (503) or the asset
    `--max-queued-per-asset` (429), both with `Retry-After`, and when the disk would keep
    less than `--min-free-space` (507). While the server cannot reach its database
    (PostgreSQL restarting), calls that need it answer 503 `Database unavailable` with
    `Retry-After`. No attempt computes longer than
    `--job-timeout-seconds` (1 h; the job then fails with kind `timeout`). HTTP/1.1 only.
  license:
    name: see the repository
servers:
  - url: http://127.0.0.1:8080
    description: default `motorgear serve --listen`
security:
  - bearerAuth: []
tags:
  - name: dashboard
    description: the web pages the binary serves
  - name: health
    description: liveness, readiness, metrics and this description
  - name: jobs
    description: the job queue
  - name: assets
    description: assets and their fault trends
  - name: records
    description: uploads (measurements) of an asset and their analyses
  - name: simulations
    description: simulated records of the gear stage (alone or driven by the motor), fault campaigns, mesh stiffness

paths:
  /:
    get:
      tags: [dashboard]
      operationId: getDashboard
      summary: The dashboard
      description: |
        The dashboard's page (assets, an asset's trend and records, a record's plots, the
        jobs). Served without a token; it asks for one when the API needs it and keeps it in
        the tab's session storage. Strict `Content-Security-Policy`, `nosniff`.
      security: []
      responses:
        '200':
          description: The page.
          content:
            text/html:
              schema:
                type: string

  /ui/{file}:
    get:
      tags: [dashboard]
      operationId: getDashboardFile
      summary: The dashboard's script and style
      security: []
      parameters:
        - name: file
          in: path
          required: true
          schema:
            type: string
            enum: [app.js, style.css]
      responses:
        '200':
          description: The file.
          content:
            text/javascript:
              schema:
                type: string
            text/css:
              schema:
                type: string
        '404':
          $ref: '#/components/responses/NotFound'

  /healthz:
    get:
      tags: [health]
      operationId: getHealthz
      summary: Liveness
      description: Answers as long as the process serves HTTP. No token needed.
      security: []
      responses:
        '200':
          description: The process is alive.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [status]
                properties:
                  status:
                    type: string
                    const: ok

  /readyz:
    get:
      tags: [health]
      operationId: getReadyz
      summary: Readiness
      description: |
        Ready when the database answers and the server is not shutting down. No token needed.
      security: []
      responses:
        '200':
          description: Ready to take requests.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [status]
                properties:
                  status:
                    type: string
                    const: ready
        '503':
          $ref: '#/components/responses/NotReady'

  /metrics:
    get:
      tags: [health]
      operationId: getMetrics
      summary: Prometheus/OpenMetrics metrics
      description: |
        OpenMetrics text format (Prometheus scrapes it as is):
        `motorgear_build_info{version}`; `motorgear_jobs{state}` and `motorgear_queue_depth`
        (gauges); `motorgear_connections_open` (gauge) and
        `motorgear_connections_refused_total` (counter: connections answered 503 over
        `--max-connections`); `motorgear_job_run_seconds{kind,outcome}` and
        `motorgear_http_request_seconds{method,route,status}` (histograms, seconds; methods
        other than the standard ones count as `OTHER`).

        Per asset, channel and indicator (`fm4`, `m6a`, `kurtosis`, `na4`, `rms`, ...), gauges
        of the latest record's value, `motorgear_indicator{asset,channel,indicator}`, and of
        its IRatio against the asset's baseline,
        `motorgear_indicator_iratio_percent{asset,channel,indicator}` (%, absent while
        undefined), so an alert can fire on a threshold. Cardinality: one series per asset,
        channel and indicator (never per record), for at most `--metrics-max-assets` assets
        in name order; `motorgear_indicator_assets_omitted` counts the others. Needs a token
        (read scope) when tokens are configured.
      responses:
        '200':
          description: The metrics.
          content:
            application/openmetrics-text; version=1.0.0; charset=utf-8:
              schema:
                type: string
        '401':
          $ref: '#/components/responses/Unauthorized'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /openapi.yaml:
    get:
      tags: [health]
      operationId: getOpenApi
      summary: This API description
      description: The OpenAPI 3.1 document compiled into the binary. No token needed.
      security: []
      responses:
        '200':
          description: The OpenAPI document (YAML; a client parses it into this object).
          content:
            application/yaml:
              schema:
                type: object
                required: [openapi, info, paths, components]

  /v1/auth:
    get:
      tags: [health]
      operationId: getAuth
      summary: What this request's token may do
      description: |
        Open (no token needed). `tokens_required`: whether the server has tokens
        configured; `scope`: `read` or `write` for this request's token (`write` when no
        tokens are configured), null when tokens are required and the request has no valid
        one, so that a client asks for a token without first provoking a 401.
      security: []
      responses:
        '200':
          description: The scope.
          content:
            application/json:
              schema:
                type: object
                additionalProperties: false
                required: [tokens_required, scope]
                properties:
                  tokens_required:
                    type: boolean
                  scope:
                    type: [string, 'null']
                    enum: [read, write, null]

  /v1/jobs:
    get:
      tags: [jobs]
      operationId: listJobs
      summary: List jobs
      description: |
        Jobs newest first (by id, a UUIDv7), optionally filtered by state, kind, asset and
        parent (a campaign's scenario jobs).
        When there are more, `next_cursor` is set and a `Link: <...>; rel="next"` header
        gives the next page's URL (same filters and limit). Unknown query parameters are a
        400.
      parameters:
        - name: state
          in: query
          description: Only jobs in this state.
          schema:
            $ref: '#/components/schemas/JobState'
        - name: kind
          in: query
          description: Only jobs of this kind (`analyze`, `simulate`, `campaign`, `campaign-scenario`).
          schema:
            type: string
          example: analyze
        - name: asset
          in: query
          description: Only jobs of this asset.
          schema:
            type: string
        - name: parent
          in: query
          description: Only the children of this job (the scenario jobs of a campaign).
          schema:
            type: string
        - $ref: '#/components/parameters/JobCursor'
        - $ref: '#/components/parameters/JobLimit'
      responses:
        '200':
          description: A page of jobs.
          headers:
            Link:
              $ref: '#/components/headers/Link'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/JobList'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/jobs/{id}:
    get:
      tags: [jobs]
      operationId: getJob
      summary: Read a job
      description: Poll this (the `Location` of a submission) until `state` is final.
      parameters:
        - $ref: '#/components/parameters/JobId'
      responses:
        '200':
          description: The job.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/jobs/{id}/cancel:
    post:
      tags: [jobs]
      operationId: cancelJob
      summary: Cancel a job
      description: |
        A queued job is cancelled at once (200, `state` = `cancelled`). A running job is
        asked to stop (202, `cancel_requested` = true); it ends `cancelled` when its worker
        notices, or in its final state if it finishes first. A campaign waiting for its
        scenario jobs is cancelled at once (200), and its scenario jobs with it (the running
        ones by request); cancelling one scenario job cancels its campaign and the other
        scenario jobs. A job that has already finished (succeeded, failed or cancelled)
        gives 409. No request body.
      parameters:
        - $ref: '#/components/parameters/JobId'
      responses:
        '200':
          description: The job was queued (or was a campaign waiting for its scenario jobs) and is now cancelled.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '202':
          description: The job is running; it was asked to stop.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '403':
          $ref: '#/components/responses/Forbidden'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/jobs/{id}/result:
    get:
      tags: [jobs]
      operationId: getJobResult
      summary: Result of a succeeded job
      description: |
        The result document of a succeeded job; it never changes (`Cache-Control:
        max-age=31536000, immutable`). An analysis job gives `JobResult`, a simulation job
        `SimulationResult` (or `SimulationAnalysisResult` when attached to an asset), a
        campaign job `CampaignResult`. A job that is queued, running, cancelled or failed gives
        409 (for a failed job the detail carries the job's error detail).
      parameters:
        - $ref: '#/components/parameters/JobId'
      responses:
        '200':
          description: The result.
          headers:
            Cache-Control:
              description: Always `max-age=31536000, immutable`.
              schema:
                type: string
                const: max-age=31536000, immutable
          content:
            application/json:
              schema:
                anyOf:
                  - $ref: '#/components/schemas/JobResult'
                  - $ref: '#/components/schemas/SimulationAnalysisResult'
                  - $ref: '#/components/schemas/SimulationResult'
                  - $ref: '#/components/schemas/CampaignResult'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        '410':
          $ref: '#/components/responses/Gone'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/assets:
    get:
      tags: [assets]
      operationId: listAssets
      summary: List assets
      description: |
        Every asset (created by its first upload), by name, with record counts. Not paged.
      responses:
        '200':
          description: The assets.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/AssetList'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/assets/{asset}/records:
    get:
      tags: [records]
      operationId: listRecords
      summary: List an asset's records
      description: |
        Records in measurement order (`measured_at`, then id; newest first with
        `order=desc`, the pages then continuing towards older records), without the per-channel
        `report` (read one record for that). When there are more, `next_cursor` is set and a
        `Link: <...>; rel="next"` header gives the next page's URL. (A `limit` that is not
        an integer is rejected by the framework with a plain-text 400.)
      parameters:
        - $ref: '#/components/parameters/Asset'
        - $ref: '#/components/parameters/RecordCursor'
        - $ref: '#/components/parameters/RecordLimit'
        - $ref: '#/components/parameters/RecordOrder'
      responses:
        '200':
          description: A page of records.
          headers:
            Link:
              $ref: '#/components/headers/Link'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/RecordList'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'
    post:
      tags: [records]
      operationId: uploadRecord
      summary: Upload a record and queue its analysis
      description: |
        Stores one measurement of the asset (creating the asset if new) and queues its
        analysis job (kind `analyze`, 3 attempts). Answers 202 with the job, its `record_id`
        and `Location: /v1/jobs/{id}`; the result (`GET /v1/jobs/{id}/result`) holds one
        record object per signal column. The body is streamed to disk and limited to the
        server's `--body-limit` (default 1 GiB; 413 beyond).

        Two forms:

        - **Raw CSV**, `Content-Type: text/csv` (`application/csv` and `text/plain` are
          accepted too): the body is the CSV; the analysis options and the meta parameters
          (`measured_at`, `baseline`, `label`, `priority`) are query parameters. The
          encoder, if any, must be a column of the same file.
        - **Multipart**, `Content-Type: multipart/form-data`: part `file` (the CSV,
          required), optional part `encoder` (a separate encoder CSV; it becomes
          `encoder_file`), optional part `options` (a JSON `AnalysisOptions` object), and
          text parts `measured_at`, `baseline`, `label`, `priority`. With an `options` part,
          the query may hold only meta parameters. Without one, the analysis options are
          read from the query as in the raw form, and so are the meta parameters (meta
          parts are then overridden by the query's values, or the defaults).

        `encoder_file` is set by the server and rejected (400) in the query and in the
        `options` part. Unknown parameters or parts, malformed values and a missing `signal`
        give 400, naming the parameter in snake_case; contradicting options and a CSV
        header lacking a selected column give 422 (the `field` member names the option).
        Data errors found while analysing (a bad cell, too few revolutions) fail the job
        instead, with the place in its `error.detail`.

        `Idempotency-Key` (1 to 255 visible ASCII characters, scoped to this asset): a
        retry with the same key and the same body, options and meta parameters returns the
        first job (202, `Idempotent-Replayed: true`) and stores nothing; the same key with a
        different request is a 422. The fingerprint covers what the client sent, so a
        retry without `measured_at` replays too (the record keeps the first receipt time).
      parameters:
        - $ref: '#/components/parameters/Asset'
        - $ref: '#/components/parameters/IdempotencyKey'
        - $ref: '#/components/parameters/opt-signal'
        - $ref: '#/components/parameters/opt-time'
        - $ref: '#/components/parameters/opt-fs'
        - $ref: '#/components/parameters/opt-encoder'
        - $ref: '#/components/parameters/opt-encoder_kind'
        - $ref: '#/components/parameters/opt-encoder_time'
        - $ref: '#/components/parameters/opt-ppr'
        - $ref: '#/components/parameters/opt-shaft_hz'
        - $ref: '#/components/parameters/opt-period_samples'
        - $ref: '#/components/parameters/opt-period_tolerance'
        - $ref: '#/components/parameters/opt-period_method'
        - $ref: '#/components/parameters/opt-track_order'
        - $ref: '#/components/parameters/opt-speed_range'
        - $ref: '#/components/parameters/opt-gearbox'
        - $ref: '#/components/parameters/opt-zs'
        - $ref: '#/components/parameters/opt-zp'
        - $ref: '#/components/parameters/opt-zr'
        - $ref: '#/components/parameters/opt-planets'
        - $ref: '#/components/parameters/opt-encoder_shaft'
        - $ref: '#/components/parameters/opt-target'
        - $ref: '#/components/parameters/opt-mesh_order'
        - $ref: '#/components/parameters/opt-samples_per_rev'
        - $ref: '#/components/parameters/opt-harmonics'
        - $ref: '#/components/parameters/opt-sidebands'
        - $ref: '#/components/parameters/opt-remove_shaft_orders'
        - $ref: '#/components/parameters/opt-spectrum_segment'
        - $ref: '#/components/parameters/opt-welch_segment'
        - $ref: '#/components/parameters/opt-max_frequency_hz'
        - $ref: '#/components/parameters/opt-peaks'
        - $ref: '#/components/parameters/opt-supply_hz'
        - $ref: '#/components/parameters/opt-poles'
        - $ref: '#/components/parameters/opt-rotor_bars'
        - $ref: '#/components/parameters/opt-delimiter'
        - $ref: '#/components/parameters/meta-measured_at'
        - $ref: '#/components/parameters/meta-baseline'
        - $ref: '#/components/parameters/meta-label'
        - $ref: '#/components/parameters/meta-priority'
      requestBody:
        required: true
        content:
          text/csv:
            schema:
              type: string
              description: |
                The record: a header row, then data rows. Columns are chosen by name
                (`signal`, `time`, `encoder`); others are ignored. Quoted cells, CRLF and a
                UTF-8 BOM are accepted; `delimiter` sets another separator.
            example: |
              time,vib,enc
              0.00000,0.012,0
              0.00005,0.015,1
          application/csv:
            schema:
              type: string
              description: As `text/csv`.
          text/plain:
            schema:
              type: string
              description: As `text/csv`.
          multipart/form-data:
            schema:
              type: object
              required: [file]
              properties:
                file:
                  type: string
                  contentMediaType: text/csv
                  description: The record CSV (required).
                encoder:
                  type: string
                  contentMediaType: text/csv
                  description: |
                    A separate encoder CSV (pulse instants, or angle/speed/pulses against its
                    own time column `encoder_time`); needs `encoder` (the column) in the
                    options and the signal's `time` or `fs`.
                options:
                  $ref: '#/components/schemas/AnalysisOptions'
                measured_at:
                  type: string
                  format: date-time
                  description: As the query parameter `measured_at`.
                baseline:
                  type: string
                  enum: ['true', 'false', '1', '0']
                  description: As the query parameter `baseline`.
                label:
                  type: string
                  maxLength: 256
                  description: As the query parameter `label`.
                priority:
                  type: string
                  pattern: '^-?[0-9]+$'
                  description: As the query parameter `priority` (-100 to 100).
            encoding:
              options:
                contentType: application/json
              file:
                contentType: text/csv, application/octet-stream
              encoder:
                contentType: text/csv, application/octet-stream
      responses:
        '202':
          description: Stored and queued (or replayed); poll the `Location`.
          headers:
            Location:
              $ref: '#/components/headers/Location'
            Idempotent-Replayed:
              $ref: '#/components/headers/IdempotentReplayed'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/UploadAccepted'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '403':
          $ref: '#/components/responses/Forbidden'
        '408':
          $ref: '#/components/responses/RequestTimeout'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '429':
          $ref: '#/components/responses/TooManyRequests'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/QueueFull'
        '507':
          $ref: '#/components/responses/InsufficientStorage'

  /v1/assets/{asset}/records/{id}:
    get:
      tags: [records]
      operationId: getRecord
      summary: Read a record
      description: |
        The record with, per analysed channel, its full record object (`report`, as in the
        job result). `channels` is empty until the analysis has succeeded.
      parameters:
        - $ref: '#/components/parameters/AssetPath'
        - $ref: '#/components/parameters/RecordId'
      responses:
        '200':
          description: The record.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Record'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'
    patch:
      tags: [records]
      operationId: setRecordBaseline
      summary: Mark or unmark a record as baseline
      description: |
        Sets the record's baseline flag (`{"baseline": true|false}`, `Content-Type:
        application/json`, no other member). Trends use the new flag at once; the stored
        `report` of a channel keeps the IRatio computed when it was analysed.
      parameters:
        - $ref: '#/components/parameters/AssetPath'
        - $ref: '#/components/parameters/RecordId'
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/BaselinePatch'
      responses:
        '200':
          description: The updated record (as `GET`).
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Record'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '403':
          $ref: '#/components/responses/Forbidden'
        '404':
          $ref: '#/components/responses/NotFound'
        '408':
          $ref: '#/components/responses/RequestTimeout'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'
    delete:
      tags: [records]
      operationId: deleteRecord
      summary: Delete a record
      description: |
        Removes the record, its channels and its stored files (upload, encoder, spectra).
        Its analysis job is cancelled if still queued, or asked to stop if running.
      parameters:
        - $ref: '#/components/parameters/AssetPath'
        - $ref: '#/components/parameters/RecordId'
      responses:
        '204':
          description: Deleted.
        '401':
          $ref: '#/components/responses/Unauthorized'
        '403':
          $ref: '#/components/responses/Forbidden'
        '404':
          $ref: '#/components/responses/NotFound'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/assets/{asset}/records/{id}/spectra:
    get:
      tags: [records]
      operationId: getRecordSpectra
      summary: Spectra of a record
      description: |
        The spectra of one channel of an analysed record: as JSON (all three) or as a
        two-column CSV of one of them. The amplitude spectrum and the PSD are cut at the
        upload's `max_frequency_hz`, and are null (JSON) or 404 (CSV) when the record has no
        sample rate. 409 while the record's analysis has not succeeded.
      parameters:
        - $ref: '#/components/parameters/AssetPath'
        - $ref: '#/components/parameters/RecordId'
        - name: channel
          in: query
          description: Signal column (default the record's first).
          schema:
            type: string
        - name: format
          in: query
          description: Response format.
          schema:
            type: string
            enum: [json, csv]
            default: json
        - name: spectrum
          in: query
          description: |
            For `format=csv`: which spectrum. `amplitude` gives columns
            `frequency_hz,amplitude`, `psd` gives `frequency_hz,psd_per_hz`, `order` gives
            `order,amplitude`. Ignored for JSON.
          schema:
            type: string
            enum: [amplitude, psd, order]
            default: amplitude
      responses:
        '200':
          description: The spectra.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Spectra'
            text/csv:
              schema:
                type: string
              example: |
                frequency_hz,amplitude
                0,0.0012
                0.0763,0.0011
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/assets/{asset}/trend:
    get:
      tags: [assets]
      operationId: getAssetTrend
      summary: Fault trend of one or more indicators (JSON or CSV)
      description: |
        Indicators over the asset's analysed records of one channel, in measurement order:
        each point with its value and its IRatio (paper eq 14, (X_i − X_0)/X_0 × 100 %)
        against X_0, the mean over the records currently marked as baseline; the baseline
        statistics; and NA4 over the history (residual fourth moment of each record over the
        squared mean residual variance of the records up to it). Computed on request, so it
        follows baseline changes; `from` and `to` select the records returned (the baseline
        and NA4 still use the whole history). An asset with no analysed record gives
        `channel: null` and empty lists.

        `indicator` may be repeated or comma-separated (`indicator=fm4&indicator=m6a`): the
        first one fills `value`, `iratio_percent` and `baseline` as for a single indicator;
        with several, each point also has `values` and `iratios_percent` by indicator, and
        `baselines` holds each one's statistics. `format=csv` gives one row per record:
        `measured_at,record_id,channel,baseline`, then `<indicator>,<indicator>_iratio_percent`
        per indicator (empty cells where undefined).
      parameters:
        - $ref: '#/components/parameters/Asset'
        - $ref: '#/components/parameters/TrendIndicators'
        - $ref: '#/components/parameters/TrendChannel'
        - $ref: '#/components/parameters/TrendFrom'
        - $ref: '#/components/parameters/TrendTo'
        - name: format
          in: query
          description: '`json` (default) or `csv`.'
          schema:
            type: string
            enum: [json, csv]
            default: json
        - name: na4
          in: query
          description: |
            `false` leaves the JSON's `na4` series out (the dashboard's trend does not
            read it; on a long history it is about a quarter of the answer). Default `true`.
          schema:
            type: boolean
            default: true
      responses:
        '200':
          description: The trend.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Trend'
            text/csv:
              schema:
                type: string
              example: |
                measured_at,record_id,channel,baseline,fm4,fm4_iratio_percent
                2026-01-05T08:00:00.000Z,01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f,a1,true,4.468,0
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/assets/{asset}/trend.svg:
    get:
      tags: [assets]
      operationId: getAssetTrendPlot
      summary: Fault trend of one indicator, as an SVG plot
      description: |
        The indicator against `measured_at` (900 × 500): the records as dots (red outside the
        band), the baseline records as squares, the baseline mean X_0 (dashed) with a ±3σ
        band, and the IRatio on the right-hand axis (drawn when X_0 > 0). Same parameters as
        the JSON trend, with one indicator. 409 when the asset has no analysed record or no
        record has a defined value.
      parameters:
        - $ref: '#/components/parameters/Asset'
        - $ref: '#/components/parameters/TrendIndicators'
        - $ref: '#/components/parameters/TrendChannel'
        - $ref: '#/components/parameters/TrendFrom'
        - $ref: '#/components/parameters/TrendTo'
      responses:
        '200':
          $ref: '#/components/responses/Svg'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/assets/{asset}/records/{id}/plot.svg:
    get:
      tags: [records]
      operationId: getRecordPlot
      summary: A record's waveforms or spectra, as an SVG plot
      description: |
        `kind=waveforms`: the synchronous average and the difference signal against the
        target shaft's angle (degrees). `kind=amplitude` (default), `psd`: the raw signal's
        amplitude spectrum or Welch PSD (Hz; need a sample rate); `kind=order`: the order
        spectrum of the average; `kind=speed`: the encoder shaft's speed (Hz) against time
        (s) as order tracking found it, for records analysed without an encoder whose angle
        was tracked from the vibration (`asa.angle_source` `order-tracked`), with the
        profile's mean. Spectra mark the record's peaks with their labels (mesh
        harmonics, sidebands, motor lines); long spectra are reduced to the minimum and
        maximum of each pixel column, so no peak disappears. 409 when the analysis has not
        succeeded or the record lacks what the plot needs (waveforms of records analysed
        before they were kept, spectra in Hz without a sample rate, a speed curve of a
        record whose angle was not tracked).
      parameters:
        - $ref: '#/components/parameters/AssetPath'
        - $ref: '#/components/parameters/RecordId'
        - name: kind
          in: query
          schema:
            type: string
            enum: [waveforms, amplitude, order, psd, speed]
            default: amplitude
        - name: channel
          in: query
          description: Signal column (default the record's first).
          schema:
            type: string
        - name: log
          in: query
          description: A dB axis (relative to the largest value) for spectra.
          schema:
            type: boolean
            default: false
        - name: max_x
          in: query
          description: Highest frequency (Hz) or order drawn.
          schema:
            type: number
            exclusiveMinimum: 0
      responses:
        '200':
          $ref: '#/components/responses/Svg'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/simulations:
    post:
      tags: [simulations]
      operationId: submitSimulation
      summary: Simulate a scenario and queue the analysis of its series
      description: |
        Queues a `simulate` job (3 attempts). The job integrates the lateral-torsional model
        of the planetary stage for the scenario, writes the recorded time series as CSV
        (`series_url`, available once the job has succeeded), and passes that CSV through
        the diagnostics pipeline unchanged: ASA over planet revolutions (encoder
        `sun_angle`, kind `angle`, target `planet`, the scenario's tooth counts) of every
        mesh force `f_sp1..N`, `f_rp1..N` and of the housing acceleration `ring_ax`,
        `ring_ay`. Answers 202 with the job, `series_url`, `faulty_planet`, `record_id` (with
        `asset`) and `Location: /v1/jobs/{id}`. The result (`GET /v1/jobs/{id}/result`) is a
        `SimulationResult`, or a `SimulationAnalysisResult` with `asset`.

        The scenario is `scenario` (members not given take the `Scenario` defaults), or the
        preset `preset` (`g0` healthy; `g25`, `g50`, `g75` a root crack of level 25, 50 or
        75 % on tooth 0 of planet 1: the paper's decoupled cases, sun driven at 14.911 Hz,
        35 % load; `b0g0`, `b1g0`, `b1g25`, `b1g75`, `b0g25`, `b0g75` the coupled cases,
        the sun driven by the induction motor through a shaft, with 0 or 1 broken rotor
        bar), or with neither the defaults (healthy, decoupled, named `custom`). A scenario
        with a `motor` is coupled: the motor's permeance network sets the speed. `set` then
        overrides members by dotted key, as the CLI's `--set`
        (`{"crack.level": 0.5, "operating.load_torque_n_m": 200}`); setting a member of an
        absent `crack` creates the crack with its defaults first.

        With `asset`, the series also becomes a record of that asset, created at once (with
        `measured_at`, `baseline` and `label`; its `upload_bytes` is 0) and analysed like an
        upload: NA4 and IRatio against the asset's history, so it joins the asset's records
        and trend. Deleting the record deletes the series too.

        Checked before answering: a body that is not JSON (or over 1 MiB), unknown members,
        ill-typed members and a malformed `asset` (`field` `asset`) give 400. `preset`
        together with `scenario`, an unknown preset (`field` `preset`), a `scenario` that
        does not deserialise (an unknown or ill-typed member; `field` `scenario`), an
        override that cannot be applied (`field` `set.<key>`), `duration_s` above the
        service's limit of 60 s (`field` `duration_s`), a malformed `measured_at` (`field`
        `measured_at`), and a geometry, crack, physics, operating point, motor or run
        setting out of range or inconsistent give 422, `field` naming the member by its path
        in the scenario document, where the body has it: `scenario.gear.x_ring` in a
        `scenario`, `set.crack.level` for an override's key, else the preset's member
        (`motor.bar_faults[0].resistance_factor`). What needs the mesh
        tables (`mesh.table_points` below 16, `mesh.crack_slices` 0, `mesh.spacing_errors_m`,
        `mesh.nominal_force_n`) and an integration that diverges fail the job instead
        (error kind `invalid`).

        `Idempotency-Key` (scoped to this route): a retry with the same key and the same
        resolved scenario (after preset and overrides), `asset`, `measured_at`, `baseline`,
        `label` and `priority` returns the first job (202, `Idempotent-Replayed: true`; that
        body has `series_url` but neither `faulty_planet` nor `record_id`) and queues
        nothing; the same key with a different request is a 422.
      parameters:
        - $ref: '#/components/parameters/IdempotencyKey'
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/SimulationRequest'
            examples:
              preset:
                summary: A cracked preset, shortened, attached to an asset
                value:
                  preset: g75
                  set:
                    duration_s: 1.0
                    settle_s: 0.1
                  asset: sim-rig
                  measured_at: '2026-02-01T00:00:00Z'
              scenario:
                summary: A scenario document
                value:
                  scenario:
                    name: heavy-load
                    operating:
                      load_torque_n_m: 250
                    crack:
                      planet: 1
                      level: 0.5
                    duration_s: 2
      responses:
        '202':
          description: Queued (or replayed); poll the `Location`.
          headers:
            Location:
              $ref: '#/components/headers/Location'
            Idempotent-Replayed:
              $ref: '#/components/headers/IdempotentReplayed'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SimulationAccepted'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '403':
          $ref: '#/components/responses/Forbidden'
        '408':
          $ref: '#/components/responses/RequestTimeout'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '429':
          $ref: '#/components/responses/TooManyRequests'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/QueueFull'
        '507':
          $ref: '#/components/responses/InsufficientStorage'

  /v1/simulations/{id}/series:
    get:
      tags: [simulations]
      operationId: getSimulationSeries
      summary: Time series of a simulation (CSV)
      description: |
        The recorded time series of a succeeded `simulate` job, streamed as CSV
        (`Content-Type: text/csv; charset=utf-8`, `Content-Disposition: attachment;
        filename="simulation.csv"`): the file `motorgear analyze` reads (`--signal f_sp1
        --encoder sun_angle --encoder-kind angle --target planet`). A header row, then one
        row per sample (round(`duration_s` × `sample_rate_hz`) rows, recorded after
        `settle_s`), every value in its shortest round-trip decimal form. N is the number of
        planets (`gear.n_planets`); the columns, in this order (also listed with their units
        in the result's `simulation.series.columns`):

        | column | unit | meaning |
        |---|---|---|
        | `time` | s | from the start of the record (after settling) |
        | `sun_angle` | rad | sun shaft angle, unwrapped: the encoder |
        | `carrier_angle` | rad | carrier angle, unwrapped |
        | `f_sp1..N` | N | sun-planet mesh force of planet n (planet 1 is the cracked one by default) |
        | `f_rp1..N` | N | ring-planet mesh force |
        | `ring_ax`, `ring_ay` | m/s² | ring (housing) acceleration in the housing frame |
        | `sun_speed_hz`, `carrier_speed_hz` | Hz | absolute shaft speeds |
        | `planet_speed_hz1..N` | Hz | planet spin relative to the carrier, positive in its running direction |
        | `dte_sp1..N`, `dte_rp1..N` | m | dynamic transmission error: mesh deflection along the line of action |
        | `k_sp1..N`, `k_rp1..N` | N/m | mesh stiffness at that instant (with `mesh.tooth_errors`: of the pairs carrying load) |
        | `sun_torque` | N m | torque on the sun from its input (the drive's torque for a prescribed speed); coupled: the electromagnetic torque on the rotor |

        Coupled scenarios (with `motor`) add five columns at the end:

        | column | unit | meaning |
        |---|---|---|
        | `i_a`, `i_b`, `i_c` | A | line currents (delta: i_A = i_ab − i_ca) |
        | `torque_em` | N m | electromagnetic torque |
        | `motor_speed_hz` | Hz | rotor speed |

        404 when the id is not a `simulate` job, or when its series was deleted (with the
        record of a simulation attached to an asset). 409 while the job is queued or
        running, and when it failed or was cancelled.
      parameters:
        - $ref: '#/components/parameters/JobId'
      responses:
        '200':
          description: The series.
          headers:
            Content-Disposition:
              description: Always `attachment; filename="simulation.csv"`.
              schema:
                type: string
                const: 'attachment; filename="simulation.csv"'
          content:
            text/csv:
              schema:
                type: string
              example: |
                time,sun_angle,carrier_angle,f_sp1,f_sp2,f_sp3,f_sp4,f_rp1,f_rp2,f_rp3,f_rp4,ring_ax,ring_ay,sun_speed_hz,carrier_speed_hz,planet_speed_hz1,planet_speed_hz2,planet_speed_hz3,planet_speed_hz4,dte_sp1,dte_sp2,dte_sp3,dte_sp4,dte_rp1,dte_rp2,dte_rp3,dte_rp4,k_sp1,k_sp2,k_sp3,k_sp4,k_rp1,k_rp2,k_rp3,k_rp4,sun_torque
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/simulations/{id}/plot.svg:
    get:
      tags: [simulations]
      operationId: getSimulationPlot
      summary: A column of a simulation's series, as an SVG plot
      description: |
        One column of the simulated series against time (s), with its unit. 409 until the
        simulation has succeeded; 404 for an unknown column (the message lists them).
      parameters:
        - $ref: '#/components/parameters/JobId'
        - name: column
          in: query
          description: Column of the series (default `f_sp1`, the faulty planet's sun-planet mesh force).
          schema:
            type: string
            default: f_sp1
        - name: from_s
          in: query
          description: First time drawn (s).
          schema:
            type: number
        - name: to_s
          in: query
          description: Last time drawn (s).
          schema:
            type: number
      responses:
        '200':
          $ref: '#/components/responses/Svg'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '404':
          $ref: '#/components/responses/NotFound'
        '409':
          $ref: '#/components/responses/Conflict'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/campaigns:
    post:
      tags: [simulations]
      operationId: submitCampaign
      summary: Run a fault campaign (the paper's tables 3-5)
      description: |
        Submits a `campaign` job fanned out into one `campaign-scenario` job per scenario
        (3 attempts each), all in one transaction: any worker of any process claims the
        scenario jobs (`GET /v1/jobs?parent={id}` lists them), each simulated and its faulty
        planet's sun-planet mesh force passed through the diagnostics pipeline unchanged (ASA
        over planet revolutions). The campaign's job waits `running` while they run, its
        progress the mean of theirs; when the last succeeds it is queued and joins their
        results. A scenario job that fails for good fails the campaign (its `error` is the
        scenario's, naming it `scenarios[i] (name)`, with the scenario job's `job_id`), one
        that is cancelled cancels it, and cancelling the campaign cancels its scenario jobs.
        `threads` is accepted and ignored (each scenario runs on one worker's thread).
        Answers 202 with the job and `Location: /v1/jobs/{id}`; the
        result (`GET /v1/jobs/{id}/result`) is a `CampaignResult`: FM4, M6A and Kurtosis per
        scenario with their IRatio (eq 14) against the group's healthy case (`b0g0` coupled,
        `g0` decoupled), the motor current signature of the coupled scenarios, and every
        scenario's summary and spectra.

        Exactly one of `paper: true` (the nine scenarios b0g0, b1g0, b1g25, b1g75, b0g25,
        b0g75, g0, g25, g75), `presets` or `scenarios`. Checked before answering: a body
        that is not JSON or has unknown members is a 400; none or several of the three, an
        unknown preset (`field` `presets[i]`), a scenario that does not deserialise (`field`
        `scenarios[i]`) or is out of range (`field` `scenarios[i]` and the member's path,
        e.g. `scenarios[1].crack.level`), two scenarios with the same name, more than 16 scenarios, or a duration
        over 60 s give 422.

        `Idempotency-Key` (scoped to this route): a retry with the same key and the same
        resolved campaign and priority returns the first job.
      parameters:
        - $ref: '#/components/parameters/IdempotencyKey'
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/CampaignRequest'
            examples:
              paper:
                summary: The paper's campaign
                value:
                  paper: true
              short:
                summary: Three coupled presets, 4 s each
                value:
                  presets: [b0g0, b1g0, b0g25]
                  duration_s: 4
      responses:
        '202':
          description: Queued (or replayed); poll the `Location`.
          headers:
            Location:
              $ref: '#/components/headers/Location'
            Idempotent-Replayed:
              $ref: '#/components/headers/IdempotentReplayed'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Job'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '403':
          $ref: '#/components/responses/Forbidden'
        '408':
          $ref: '#/components/responses/RequestTimeout'
        '413':
          $ref: '#/components/responses/PayloadTooLarge'
        '415':
          $ref: '#/components/responses/UnsupportedMediaType'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/QueueFull'
        '507':
          $ref: '#/components/responses/InsufficientStorage'

  /v1/mesh-stiffness:
    get:
      tags: [simulations]
      operationId: getMeshStiffness
      summary: Time-varying mesh stiffness of a planet's mesh
      description: |
        The total mesh stiffness of planet 1's (index 0) sun-planet or ring-planet mesh over
        one planet revolution relative to the carrier (potential energy method, paper eqs
        6-7), healthy or with a root crack on one of that planet's teeth, for the default
        stage (the `GearParams` defaults: the paper's PG1, 13/24/62, four planets) with the
        default `MeshStiffnessOptions`; the same document as `motorgear mesh-stiffness
        --json`. Computed on request. The parameters are the CLI's flags in snake_case.

        Unknown parameters and values of the wrong type (`points=abc`, a negative
        `crack_tooth`) give 400. A `pair` other than the two meshes (`field` `pair`),
        `points` outside 2 to 100000 (`field` `points`) and crack values out of range
        (`field` `crack`, the detail naming the parameter) give 422.
      parameters:
        - name: pair
          in: query
          description: The mesh.
          schema:
            type: string
            enum: [sun-planet, ring-planet]
            default: sun-planet
        - name: crack_level
          in: query
          description: |
            Crack level (fraction): the cracked fraction of the face width, W_c / L (the
            paper's measure); 0 is healthy.
          schema:
            type: number
            minimum: 0
            maximum: 1
            default: 0
        - name: crack_depth_ratio
          in: query
          description: |
            Crack depth at the cracked face relative to q_max = h_root / sin ν, the crack tip
            on the centre-line (fraction; 0 is healthy): below 1 for the `section` model, up
            to 1.8 for `fracture`.
          schema:
            type: number
            minimum: 0
            maximum: 1.8
            default: 0.5
        - name: crack_angle_deg
          in: query
          description: ν, the crack's angle to the tooth centre-line (degrees).
          schema:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 90
            default: 45
        - name: crack_model
          in: query
          description: |
            How the crack softens the tooth: `section` (Tian's cut section) or `fracture`
            (the edge crack's flexibility from fracture mechanics; it opens under the sun
            mesh's load only, so the ring-planet mesh stays healthy).
          schema:
            type: string
            enum: [section, fracture]
            default: section
        - name: crack_profile
          in: query
          description: |
            The crack's depth along the cracked width: `parabolic` (q₀ √(1 − z/W_c), deepest
            at the cracked face) or `uniform` (q₀ over the whole cracked width).
          schema:
            type: string
            enum: [parabolic, uniform]
            default: parabolic
        - name: crack_tooth
          in: query
          description: The cracked planet tooth (0-based, below Z_p = 24).
          schema:
            type: integer
            minimum: 0
            maximum: 23
            default: 0
        - name: points
          in: query
          description: Evenly spaced planet rolls over the revolution, from 0.
          schema:
            type: integer
            minimum: 2
            maximum: 100000
            default: 2400
      responses:
        '200':
          description: The curve and its summary.
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/MeshStiffnessReport'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

  /v1/mesh-stiffness.svg:
    get:
      tags: [simulations]
      operationId: getMeshStiffnessPlot
      summary: A mesh's stiffness over a planet revolution, as an SVG plot
      description: |
        The same query as `GET /v1/mesh-stiffness`: the healthy curve, and the cracked one
        when `crack_level` > 0, against the planet's roll relative to the carrier (degrees).
      parameters:
        - name: pair
          in: query
          description: The mesh.
          schema:
            type: string
            enum: [sun-planet, ring-planet]
            default: sun-planet
        - name: crack_level
          in: query
          description: |
            Crack level (fraction): the cracked fraction of the face width, W_c / L (the
            paper's measure); 0 is healthy.
          schema:
            type: number
            minimum: 0
            maximum: 1
            default: 0
        - name: crack_depth_ratio
          in: query
          description: |
            Crack depth at the cracked face relative to q_max = h_root / sin ν, the crack tip
            on the centre-line (fraction; 0 is healthy): below 1 for the `section` model, up
            to 1.8 for `fracture`.
          schema:
            type: number
            minimum: 0
            maximum: 1.8
            default: 0.5
        - name: crack_angle_deg
          in: query
          description: ν, the crack's angle to the tooth centre-line (degrees).
          schema:
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 90
            default: 45
        - name: crack_model
          in: query
          description: |
            How the crack softens the tooth: `section` (Tian's cut section) or `fracture`
            (the edge crack's flexibility from fracture mechanics; it opens under the sun
            mesh's load only, so the ring-planet mesh stays healthy).
          schema:
            type: string
            enum: [section, fracture]
            default: section
        - name: crack_profile
          in: query
          description: |
            The crack's depth along the cracked width: `parabolic` (q₀ √(1 − z/W_c), deepest
            at the cracked face) or `uniform` (q₀ over the whole cracked width).
          schema:
            type: string
            enum: [parabolic, uniform]
            default: parabolic
        - name: crack_tooth
          in: query
          description: The cracked planet tooth (0-based, below Z_p = 24).
          schema:
            type: integer
            minimum: 0
            maximum: 23
            default: 0
        - name: points
          in: query
          description: Evenly spaced planet rolls over the revolution, from 0.
          schema:
            type: integer
            minimum: 2
            maximum: 100000
            default: 2400
      responses:
        '200':
          $ref: '#/components/responses/Svg'
        '400':
          $ref: '#/components/responses/BadRequest'
        '401':
          $ref: '#/components/responses/Unauthorized'
        '422':
          $ref: '#/components/responses/Unprocessable'
        '500':
          $ref: '#/components/responses/InternalError'
        '503':
          $ref: '#/components/responses/DatabaseUnavailable'

components:
  securitySchemes:
    bearerAuth:
      type: http
      scheme: bearer
      description: |
        A token from `MOTORGEAR_TOKENS` (`scope:token` pairs, comma-separated; scopes `read`
        and `write`, tokens of 8 characters or more). Read tokens may GET; write tokens may
        do everything. Not enforced when no tokens are configured.

  headers:
    Location:
      description: The job, `/v1/jobs/{id}`.
      schema:
        type: string
      example: /v1/jobs/01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f
    IdempotentReplayed:
      description: |
        `true` when the response replays the job first submitted with this
        `Idempotency-Key`; absent otherwise.
      schema:
        type: string
        const: 'true'
    Link:
      description: |
        The next page, `<URL>; rel="next"`, present only when there is one.
      schema:
        type: string
      example: '</v1/jobs?cursor=01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f&limit=50>; rel="next"'
    RetryAfter:
      description: Seconds to wait before trying again.
      schema:
        type: integer
        minimum: 1
      example: 30
    WWWAuthenticate:
      description: Always `Bearer`.
      schema:
        type: string
        const: Bearer

  parameters:
    Asset:
      name: asset
      in: path
      required: true
      description: |
        Asset name: 1 to 128 letters, digits, `.`, `_` or `-`, not starting with `.`
        (checked: 400 otherwise).
      schema:
        type: string
        pattern: '^[A-Za-z0-9_\-][A-Za-z0-9._\-]{0,127}$'
      example: gearbox-7
    AssetPath:
      name: asset
      in: path
      required: true
      description: Asset name (a record of another asset is a 404).
      schema:
        type: string
      example: gearbox-7
    JobId:
      name: id
      in: path
      required: true
      description: Job id (UUIDv7).
      schema:
        type: string
    RecordId:
      name: id
      in: path
      required: true
      description: Record id (UUIDv7, the `record_id` of the upload).
      schema:
        type: string
    JobCursor:
      name: cursor
      in: query
      description: The `next_cursor` of the previous page (jobs older than it).
      schema:
        type: string
    JobLimit:
      name: limit
      in: query
      description: Page size.
      schema:
        type: integer
        minimum: 1
        maximum: 500
        default: 50
    RecordCursor:
      name: cursor
      in: query
      description: The `next_cursor` of the previous page (opaque; 400 when malformed).
      schema:
        type: string
        pattern: '^-?[0-9]{1,19}_[0-9a-f]{8}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{4}-[0-9a-f]{12}$'

    RecordLimit:
      name: limit
      in: query
      description: Page size (the dashboard's records table reads one page, 25 rows by default, at a time).
      schema:
        type: integer
        minimum: 1
        maximum: 1000
        default: 100
    RecordOrder:
      name: order
      in: query
      description: |
        `asc`: oldest first (the default); `desc`: newest first. The cursor of a page
        continues in the same direction, and the `Link` header keeps the order.
      schema:
        type: string
        enum: [asc, desc]
        default: asc
    TrendIndicators:
      name: indicator
      in: query
      required: true
      description: Indicator(s), repeatable or comma-separated (one for the plot).
      style: form
      explode: true
      schema:
        type: array
        minItems: 1
        items:
          $ref: '#/components/schemas/IndicatorKey'
    TrendChannel:
      name: channel
      in: query
      description: Signal column (default the asset's first analysed channel).
      schema:
        type: string
    TrendFrom:
      name: from
      in: query
      description: First `measured_at` returned (RFC 3339).
      schema:
        type: string
        format: date-time
    TrendTo:
      name: to
      in: query
      description: Last `measured_at` returned (RFC 3339).
      schema:
        type: string
        format: date-time
    IdempotencyKey:
      name: Idempotency-Key
      in: header
      description: |
        Makes a submission safe to retry: the same key with the same request returns the
        first job (`Idempotent-Replayed: true`); with a different request it is a 422.
        Keys are scoped to the route (for uploads, to the asset). 1 to 255 visible ASCII
        characters, no spaces or tabs (400 otherwise).
      schema:
        type: string
        minLength: 1
        maxLength: 255
        pattern: '^[!-~]{1,255}$'


    # Upload: the analysis options (the CLI's flags in snake_case; AnalysisOptions).
    opt-signal:
      name: signal
      in: query
      required: true
      description: |
        Vibration column(s) to analyse, by header name; each gives one record object in the
        result. Repeat the parameter or give a comma-separated list (`--signal`).
      style: form
      explode: true
      schema:
        type: array
        minItems: 1
        maxItems: 64
        items:
          type: string
          minLength: 1
          pattern: '^[^,]*[^,\s][^,]*$'
      example: [a1]
    opt-time:
      name: time
      in: query
      description: Time column (s); uniform sampling required. Excludes `fs` (`--time`).
      schema:
        type: string
    opt-fs:
      name: fs
      in: query
      description: |
        Sample rate (Hz) when there is no time column (`--fs`). Without `time` or `fs` the
        analysis works in samples and speeds in Hz are null.
      schema:
        type: number
        exclusiveMinimum: 0
        maximum: 1000000000
    opt-encoder:
      name: encoder
      in: query
      description: |
        Encoder column, in the signal file (or in the multipart `encoder` part)
        (`--encoder`). Excludes `shaft_hz` and `period_samples`.
      schema:
        type: string
    opt-encoder_kind:
      name: encoder_kind
      in: query
      description: |
        How the encoder encodes the shaft's motion (`--encoder-kind`; default `pulses`):
        `pulses` a tachometer/encoder pulse waveform (`ppr` pulses per revolution),
        `pulse-times` pulse instants in s, one per row (only in a separate encoder file),
        `angle` shaft angle in rad (wrapped or unwrapped), `speed` shaft speed in Hz.
      schema:
        $ref: '#/components/schemas/EncoderKind'
    opt-encoder_time:
      name: encoder_time
      in: query
      description: |
        Time column (s) of the separate encoder file (`--encoder-time`; default `time`;
        unused for `pulse-times`). Its clock is the signal's: t = 0 at the first signal row
        with `fs`, the signal's time column otherwise. Only with a multipart `encoder` part.
      schema:
        type: string
        default: time
    opt-ppr:
      name: ppr
      in: query
      description: Pulses per revolution of a pulse encoder (`--ppr`; default 1).
      schema:
        type: integer
        minimum: 1
        maximum: 1000000
        default: 1
    opt-shaft_hz:
      name: shaft_hz
      in: query
      description: |
        No encoder: nominal speed (Hz) of the encoder shaft; the true period is estimated
        from the signal (`--shaft-hz`). Needs `time` or `fs`; excludes `period_samples`.
      schema:
        type: number
        exclusiveMinimum: 0
        maximum: 1000000
    opt-period_samples:
      name: period_samples
      in: query
      description: |
        No encoder: nominal period (samples per encoder-shaft revolution), refined from the
        signal (`--period-samples`). Excludes `shaft_hz`.
      schema:
        type: number
        exclusiveMinimum: 0
        maximum: 1000000000
      example: 2151
    opt-period_tolerance:
      name: period_tolerance
      in: query
      description: |
        Relative half-width (fraction) of the period search around the nominal; 0 uses the
        nominal as it is (`--period-tolerance`).
      schema:
        type: number
        minimum: 0
        exclusiveMaximum: 0.5
        default: 0.05
    opt-period_method:
      name: period_method
      in: query
      description: |
        No encoder: how the period is estimated (`--period-method`). `mesh` measures the
        mesh period and multiplies it by the mesh order per encoder-shaft revolution from the
        kinematics; `autocorrelation` compares successive revolutions; `auto` uses `mesh`
        when the mesh clearly repeats in the signal (autocorrelation ≥ 0.3 at one mesh
        period) and `autocorrelation` otherwise, with a warning, and tracks the angle (as
        `track`) when the mesh period shows the speed varying along the record; `track`
        tracks the angle from the vibration itself (tacholess order tracking, see
        docs/order-tracking.md) and falls back to a constant period with a warning when it
        cannot.
      schema:
        $ref: '#/components/schemas/PeriodMethod'
    opt-track_order:
      name: track_order
      in: query
      description: |
        No encoder, order tracking: the tracked order, in orders of the encoder shaft
        (`--track-order`; default the mesh order per encoder-shaft revolution).
      schema:
        type: number
        exclusiveMinimum: 0
        maximum: 1000000
    opt-speed_range:
      name: speed_range
      in: query
      description: |
        No encoder, order tracking: relative half-width (fraction) of the speed range around
        the nominal speed in which the tracked order is searched (`--speed-range`).
      schema:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 0.5
        default: 0.2
    opt-gearbox:
      name: gearbox
      in: query
      description: |
        A preset stage (`--gearbox`): `paper`, the paper's PG1 (Z_s 13, Z_p 24, Z_r 62, four
        planets); `zs`, `zp`, `zr`, `planets` given with it override its counts. The
        kinematics are known with it, or with all four counts (some but not all of them
        without it: 422 naming the first missing one), or as a `mesh_order` alone (the
        encoder shaft's mesh, no stage). With none of these the gearbox is unknown: the
        regular signal is the dominant synchronous orders found in the average's order
        spectrum (`asa.dominant_orders`), with a warning that names them.
      schema:
        $ref: '#/components/schemas/Gearbox'
    opt-zs:
      name: zs
      in: query
      description: Sun teeth Z_s (`--zs`; 3 to 1000, fewer than `zr`; with `zp`, `zr` and `planets`, or over `gearbox`'s).
      schema:
        type: integer
        minimum: 3
        maximum: 1000
    opt-zp:
      name: zp
      in: query
      description: Planet teeth Z_p (`--zp`; 3 to 1000).
      schema:
        type: integer
        minimum: 3
        maximum: 1000
    opt-zr:
      name: zr
      in: query
      description: Ring teeth Z_r (`--zr`; more than `zs`, at most 1000).
      schema:
        type: integer
        minimum: 3
        maximum: 1000
    opt-planets:
      name: planets
      in: query
      description: Number of planets (`--planets`; 1 to 32).
      schema:
        type: integer
        minimum: 1
        maximum: 32
    opt-encoder_shaft:
      name: encoder_shaft
      in: query
      description: The shaft the encoder (or the nominal speed/period) measures (`--encoder-shaft`).
      schema:
        $ref: '#/components/schemas/EncoderShaft'
    opt-target:
      name: target
      in: query
      description: |
        The shaft whose revolutions are averaged (`--target`): `encoder` the encoder's
        shaft, `sun`, `carrier`, or `planet` (a planet's spin relative to the carrier).
      schema:
        $ref: '#/components/schemas/Target'
    opt-mesh_order:
      name: mesh_order
      in: query
      description: |
        Mesh events per target revolution (`--mesh-order`; default from the kinematics:
        Z_s·Z_r/(Z_s+Z_r) per sun revolution, Z_r per carrier revolution, Z_p per planet
        revolution). Alone, without a stage, it describes the encoder shaft's mesh: the
        target must be the encoder's shaft (else 422 naming `target`).
      schema:
        type: number
        exclusiveMinimum: 0
        maximum: 1000000
    opt-samples_per_rev:
      name: samples_per_rev
      in: query
      description: |
        Points per target revolution in the average, a power of two (`--samples-per-rev`;
        default the next power of two at or above the longest revolution in samples).
      schema:
        type: integer
        enum: [8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192, 16384, 32768, 65536, 131072, 262144, 524288, 1048576, 2097152, 4194304]
    opt-harmonics:
      name: harmonics
      in: query
      description: |
        Mesh harmonics removed (`--harmonics`; default all up to the Nyquist order; values
        above it change nothing, at most 2097152).
      schema:
        type: integer
        minimum: 1
        maximum: 2097152
    opt-sidebands:
      name: sidebands
      in: query
      description: |
        Shaft-order sidebands removed on each side of each mesh harmonic (`--sidebands`; at
        most 2097152).
      schema:
        type: integer
        minimum: 0
        maximum: 2097152
        default: 0
    opt-remove_shaft_orders:
      name: remove_shaft_orders
      in: query
      description: |
        Shaft orders 1..N removed from the difference signal (`--remove-shaft-orders`; at
        most 2097152).
      schema:
        type: integer
        minimum: 0
        maximum: 2097152
        default: 0
    opt-spectrum_segment:
      name: spectrum_segment
      in: query
      description: |
        Segment length (samples) of the amplitude spectrum (`--spectrum-segment`; default
        min(record, 262144)).
      schema:
        type: integer
        minimum: 16
        maximum: 67108864
    opt-welch_segment:
      name: welch_segment
      in: query
      description: |
        Segment length (samples) of the Welch PSD (`--welch-segment`; default min(record,
        4096)).
      schema:
        type: integer
        minimum: 16
        maximum: 67108864
    opt-max_frequency_hz:
      name: max_frequency_hz
      in: query
      description: |
        Highest frequency (Hz) kept in the stored amplitude spectrum and PSD
        (`--max-frequency-hz`; default the Nyquist frequency).
      schema:
        type: number
        exclusiveMinimum: 0
        maximum: 1000000000
    opt-peaks:
      name: peaks
      in: query
      description: Peaks reported per spectrum (`--peaks`).
      schema:
        type: integer
        minimum: 0
        maximum: 1000
        default: 10
    opt-supply_hz:
      name: supply_hz
      in: query
      description: |
        Supply frequency (Hz) of the driving motor, to label motor lines in the peaks (paper
        eqs 10-12) (`--supply-hz`).
      schema:
        type: number
        exclusiveMinimum: 0
        maximum: 100000
    opt-poles:
      name: poles
      in: query
      description: Motor poles P, an even number (poles, not pole pairs) (`--poles`).
      schema:
        type: integer
        minimum: 2
        maximum: 200
        multipleOf: 2
        default: 4
    opt-rotor_bars:
      name: rotor_bars
      in: query
      description: Motor rotor bars R (`--rotor-bars`).
      schema:
        type: integer
        minimum: 1
        maximum: 10000
        default: 40
    opt-delimiter:
      name: delimiter
      in: query
      description: |
        Field delimiter of the CSV files: one ASCII character other than a quote or newline
        (`--delimiter`; URL-encode it, e.g. `%3B` for `;`, `%09` for a tab).
      schema:
        type: string
        minLength: 1
        maxLength: 1
        pattern: '^[\x00-\x09\x0b\x0c\x0e-\x21\x23-\x7f]$'
        default: ','

    # Upload: meta parameters (not analysis options).
    meta-measured_at:
      name: measured_at
      in: query
      description: |
        When the record was measured, RFC 3339 (e.g. `2026-12-13T10:00:00Z`); default the
        time the upload is received. Orders the asset's history (NA4, trends).
      schema:
        type: string
        format: date-time
    meta-baseline:
      name: baseline
      in: query
      description: |
        Whether the record is a healthy baseline record (`true`/`1` or `false`/`0`); the
        IRatio's X_0 is the mean over the asset's baseline records.
      schema:
        type: string
        enum: ['true', 'false', '1', '0']
        default: 'false'
    meta-label:
      name: label
      in: query
      description: |
        Free label (at most 256 characters); also the record object's `file` (default
        `upload.csv`).
      schema:
        type: string
        maxLength: 256
    meta-priority:
      name: priority
      in: query
      description: Job priority, higher runs first.
      schema:
        type: integer
        minimum: -100
        maximum: 100
        default: 0

  responses:
    Svg:
      description: The plot (900 × 500, SVG 1.1; text as `<text>` in a sans-serif face).
      content:
        image/svg+xml:
          schema:
            type: string
    BadRequest:
      description: |
        Malformed request: unknown or malformed parameter, part or body; `field` names the
        parameter where one applies.
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/bad-request
            title: Bad request
            status: 400
            detail: limit must be 1 to 500
            field: limit
    Unauthorized:
      description: |
        No valid bearer token (only when tokens are configured). Without a token, unknown
        routes and methods are 401 too: nothing is told about them.
      headers:
        WWW-Authenticate:
          $ref: '#/components/headers/WWWAuthenticate'
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/unauthorized
            title: Unauthorized
            status: 401
            detail: 'send a valid token: Authorization: Bearer <token>'
    Forbidden:
      description: A read token on a write (POST, PATCH, DELETE).
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/forbidden
            title: Forbidden
            status: 403
            detail: this token has the read scope; writes need a write token
    NotFound:
      description: |
        No such job, asset, record, channel, spectrum, simulation or simulation series (or the
        route is disabled).
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/not-found
            title: Not found
            status: 404
            detail: no job 01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f
    Conflict:
      description: The resource is not in a state that allows this.
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/conflict
            title: Conflict
            status: 409
            detail: 'job 01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f has no result: it is running'
    PayloadTooLarge:
      description: The body exceeds the server's `--body-limit`.
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/payload-too-large
            title: Payload too large
            status: 413
            detail: the request body exceeds the limit of 1073741824 bytes (server flag --body-limit)
    RequestTimeout:
      description: |
        The request body arrived slower than `--min-upload-rate` after
        `--body-timeout-seconds`; nothing was stored, the connection is closed.
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/request-timeout
            title: Request timeout
            status: 408
            detail: the request body arrived slower than 16384 bytes/s (after the first 30 s); nothing was stored. Send it faster, or ask the operator to lower --min-upload-rate
    TooManyRequests:
      description: The asset has `--max-queued-per-asset` jobs queued; retry after `Retry-After`.
      headers:
        Retry-After:
          $ref: '#/components/headers/RetryAfter'
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/too-many-requests
            title: Too many requests
            status: 429
            detail: asset "gearbox-7" has 1000 jobs queued, the server's limit per asset (--max-queued-per-asset); retry once some have run
    QueueFull:
      description: The queue holds `--max-queued-jobs` jobs, or the server cannot reach its database (title `Database unavailable`); nothing was stored, retry after `Retry-After`.
      headers:
        Retry-After:
          $ref: '#/components/headers/RetryAfter'
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/queue-full
            title: Queue full
            status: 503
            detail: 10000 jobs are queued, the server's limit (--max-queued-jobs); retry later
    InsufficientStorage:
      description: The disk would keep less than `--min-free-space`; nothing was stored.
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/insufficient-storage
            title: Insufficient storage
            status: 507
            detail: the server's disk has 52428800 bytes free and keeps at least 1073741824 (--min-free-space); nothing was stored
    UnsupportedMediaType:
      description: |
        An upload that is neither CSV (`text/csv`, UTF-8) nor `multipart/form-data`, a CSV
        in another charset, a `Content-Encoding` other than gzip or deflate (then with
        `Accept-Encoding`), or a JSON route's body without `Content-Type: application/json`.
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/unsupported-media-type
            title: Unsupported media type
            status: 415
            detail: 'send the CSV as Content-Type: text/csv (options in the query) or as multipart/form-data (parts file, options, encoder)'
    Gone:
      description: The job succeeded, but its record was deleted, and its result with it.
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/gone
            title: Gone
            status: 410
            detail: job 01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f succeeded, but its record was deleted, and its result with it
    Unprocessable:
      description: |
        Well-formed but not acceptable: contradicting options, a CSV header without a
        selected column, an invalid simulation scenario, preset or override, a
        mesh-stiffness parameter out of range, or an Idempotency-Key reused with a different
        request.
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/unprocessable-content
            title: Unprocessable content
            status: 422
            detail: 'fs: give either a time column or a sample rate, not both'
            field: fs
    DatabaseUnavailable:
      description: The server cannot reach its database (PostgreSQL restarting or cut off); nothing was changed, retry after `Retry-After`.
      headers:
        Retry-After:
          $ref: '#/components/headers/RetryAfter'
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/database-unavailable
            title: Database unavailable
            status: 503
            detail: the server cannot reach its database; nothing was changed, retry later
    InternalError:
      description: The server failed (cause logged, not shown); a write changed nothing, retry later.
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/internal-error
            title: Internal error
            status: 500
            detail: the server failed to handle the request; nothing was changed if the request was a write, retry later
    NotReady:
      description: Shutting down, or the database does not answer.
      content:
        application/problem+json:
          schema:
            $ref: '#/components/schemas/Problem'
          example:
            type: /problems/not-ready
            title: Not ready
            status: 503
            detail: the server is shutting down

  schemas:
    Problem:
      type: object
      description: |
        RFC 9457 problem details. `type` is a relative URI derived from the title:
        `/problems/bad-request` (400), `/problems/unauthorized` (401),
        `/problems/forbidden` (403), `/problems/not-found` (404, also for unknown routes),
        `/problems/method-not-allowed` (405), `/problems/conflict` (409), `/problems/gone` (410),
        `/problems/request-timeout` (408), `/problems/payload-too-large` (413),
        `/problems/unsupported-media-type` (415), `/problems/unprocessable-content` (422),
        `/problems/too-many-requests` (429), `/problems/internal-error` (500),
        `/problems/not-ready` and `/problems/queue-full` (503), `/problems/service-unavailable`
        (503, a connection over `--max-connections`), `/problems/insufficient-storage` (507).
      required: [type, title, status, detail]
      properties:
        type:
          type: string
          format: uri-reference
          description: The problem type.
          example: /problems/bad-request
        title:
          type: string
          description: Short summary of the problem type.
          example: Bad request
        status:
          type: integer
          description: The HTTP status.
          example: 400
        detail:
          type: string
          description: What went wrong and what to do, for a person.
        field:
          type: string
          description: The offending field or parameter (snake_case), where one applies.

    JobState:
      type: string
      enum: [queued, running, succeeded, failed, cancelled]
      description: |
        `queued` waiting (possibly after a retry backoff), `running` claimed by a worker (or,
        for a campaign, waiting for its scenario jobs), `succeeded` with a result, `failed`
        with an error, `cancelled` by a user (or with its campaign). The last three are final.

    JobError:
      type: object
      description: |
        Why a job failed, or the last transient error of a job that is being retried.
      required: [title, detail, kind]
      properties:
        title:
          type: string
          description: |
            `invalid input`, `non-finite result`, `transient error`, `timed out`,
            `internal error`, `unknown job kind` or `lease expired`.
        detail:
          type: string
          description: |
            What went wrong (for input errors, the file, line and column; for a non-finite
            result, the field, e.g. `records[0].indicators.fm4 is NaN`).
        kind:
          type: string
          enum: [invalid, non-finite, transient, timeout, panic, lease]
          description: |
            `invalid`: the input cannot be processed, not retried; `non-finite`: the
            computation produced NaN or an infinity (the input is beyond the model's range),
            not retried; `transient`: an environment problem (also a result that could not be
            stored), retried after a backoff (1 s, doubling) up to `max_attempts`; `timeout`:
            an attempt computed longer than `--job-timeout-seconds`, not retried; `panic`:
            the job crashed; `lease`: its worker stopped heartbeating on the last allowed
            attempt.

    Job:
      description: A job of the queue.
      allOf:
        - $ref: '#/components/schemas/JobFields'
      unevaluatedProperties: false

    JobFields:
      type: object
      description: |
        The fields of every job resource: a job of the queue (`Job`), or a submission's
        answer, which adds to them (`UploadAccepted`, `SimulationAccepted`).
      required:
        - id
        - kind
        - lane
        - state
        - priority
        - asset
        - parent_id
        - attempts
        - max_attempts
        - cancel_requested
        - progress
        - error
        - created_at
        - started_at
        - finished_at
        - run_at
        - links
      properties:
        id:
          type: string
          description: Job id (UUIDv7).
        kind:
          type: string
          description: |
            Job kind; a `campaign-scenario` is one scenario of a `campaign` (its
            `parent_id`).
          enum: [analyze, simulate, campaign, campaign-scenario]
        lane:
          type: string
          enum: [short, long]
          description: |
            The queue lane: `long` for simulations and campaigns, which may hold at most
            `--long-workers` of a process's workers so that analyses (`short`) always find one.
        state:
          $ref: '#/components/schemas/JobState'
        priority:
          type: integer
          minimum: -100
          maximum: 100
          description: Higher runs first.
        asset:
          type: [string, 'null']
          description: |
            The asset of an analysis job or of a simulation attached to one; null for
            unattached simulations and campaigns.
        parent_id:
          type: [string, 'null']
          description: The campaign job of a `campaign-scenario` job; null for the others.
        attempts:
          type: integer
          description: Attempts started so far.
        max_attempts:
          type: integer
          description: Attempts before a transient failure is final.
        cancel_requested:
          type: boolean
          description: A user asked to cancel.
        progress:
          type: object
          additionalProperties: false
          required: [fraction, message]
          properties:
            fraction:
              type: number
              minimum: 0
              maximum: 1
              description: Progress of the current attempt (1 when succeeded).
            message:
              type: [string, 'null']
              description: What the job is doing.
        error:
          description: Null unless the job failed or is being retried after an error.
          anyOf:
            - $ref: '#/components/schemas/JobError'
            - type: 'null'
        created_at:
          type: string
          format: date-time
          description: Submitted (RFC 3339, UTC).
        started_at:
          type: [string, 'null']
          format: date-time
          description: First started.
        finished_at:
          type: [string, 'null']
          format: date-time
          description: Reached a final state.
        run_at:
          type: string
          format: date-time
          description: Not claimed before this time (retry backoff).
        links:
          type: object
          additionalProperties: false
          required: [self, cancel]
          properties:
            self:
              type: string
              example: /v1/jobs/01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f
            cancel:
              type: string
              example: /v1/jobs/01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f/cancel
            result:
              type: string
              description: Only when `state` is `succeeded`.
              example: /v1/jobs/01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f/result

    UploadAccepted:
      description: The analysis job of an upload, with the id of the stored record.
      unevaluatedProperties: false
      allOf:
        - $ref: '#/components/schemas/JobFields'
        - type: object
          required: [record_id]
          properties:
            record_id:
              type: [string, 'null']
              description: |
                The record (UUIDv7), `/v1/assets/{asset}/records/{record_id}`; null only on a
                replay whose stored input names none.

    JobList:
      type: object
      additionalProperties: false
      required: [jobs, next_cursor]
      properties:
        jobs:
          type: array
          items:
            $ref: '#/components/schemas/Job'
        next_cursor:
          type: [string, 'null']
          description: Cursor of the next page; null on the last page.

    JobResult:
      type: object
      description: Result of an analysis job.
      required: [record_id, asset, records]
      properties:
        record_id:
          type: string
          description: The record analysed.
        asset:
          type: string
          description: Its asset.
        records:
          type: array
          description: One record object per signal column, in the order of `signal`.
          items:
            $ref: '#/components/schemas/RecordReport'

    Asset:
      type: object
      additionalProperties: false
      required: [name, records, baseline_records, last_measured_at, created_at, latest, links]
      properties:
        name:
          type: string
        records:
          type: integer
          description: Number of records.
        baseline_records:
          type: integer
          description: Number of records marked as baseline.
        last_measured_at:
          type: [string, 'null']
          format: date-time
          description: Latest `measured_at`; null without records.
        created_at:
          type: string
          format: date-time
          description: First upload.
        latest:
          description: |
            The latest analysed record of the asset's first channel: FM4 and M6A with their
            IRatio against the baseline mean, and `status`: `alarm` when either IRatio is at
            or above the alarm level, `warning` at or above the warning level, `ok` below,
            `unknown` without a baseline. Null before any record is analysed.
          anyOf:
            - type: 'null'
            - type: object
              additionalProperties: false
              required: [channel, record_id, measured_at, fm4, m6a, status]
              properties:
                channel:
                  type: string
                record_id:
                  type: string
                measured_at:
                  type: string
                  format: date-time
                fm4:
                  $ref: '#/components/schemas/LatestIndicator'
                m6a:
                  $ref: '#/components/schemas/LatestIndicator'
                status:
                  type: string
                  enum: [ok, warning, alarm, unknown]
        links:
          type: object
          additionalProperties: false
          required: [records, trend]
          properties:
            records:
              type: string
              example: /v1/assets/gearbox-7/records
            trend:
              type: string
              example: /v1/assets/gearbox-7/trend?indicator=fm4

    LatestIndicator:
      type: object
      additionalProperties: false
      required: [value, iratio_percent]
      properties:
        value:
          type: [number, 'null']
        iratio_percent:
          type: [number, 'null']

    AssetList:
      type: object
      additionalProperties: false
      required: [assets, thresholds]
      properties:
        assets:
          type: array
          items:
            $ref: '#/components/schemas/Asset'
        thresholds:
          type: object
          description: |
            The IRatio levels of `latest.status` (`serve --iratio-warning-percent`,
            `--iratio-alarm-percent`).
          additionalProperties: false
          required: [iratio_warning_percent, iratio_alarm_percent]
          properties:
            iratio_warning_percent:
              type: number
            iratio_alarm_percent:
              type: number

    RecordChannel:
      type: object
      description: One analysed signal column of a record.
      required: [channel, indicators]
      properties:
        channel:
          type: string
          description: Signal column.
        indicators:
          $ref: '#/components/schemas/Indicators'
        report:
          $ref: '#/components/schemas/RecordReport'

    Record:
      type: object
      description: |
        One upload (measurement) of an asset. `channels[].report` is present when reading
        one record (GET, PATCH), absent in listings.
      required:
        - id
        - asset
        - measured_at
        - label
        - baseline
        - upload_bytes
        - upload_purged_at
        - created_at
        - job
        - indicators
        - channels
        - links
      properties:
        id:
          type: string
          description: Record id (UUIDv7).
        asset:
          type: string
        measured_at:
          type: string
          format: date-time
          description: Measurement time (RFC 3339, UTC).
        label:
          type: [string, 'null']
          description: The upload's label.
        baseline:
          type: boolean
          description: Marked as a healthy baseline record.
        upload_bytes:
          type: integer
          description: Size of the upload (bytes; CSV and encoder CSV); 0 for a simulated record.
        upload_purged_at:
          type: [string, 'null']
          format: date-time
          description: |
            When the upload was removed by the retention rule (a record whose analysis failed
            or was cancelled keeps its upload for `--failed-upload-retention-days`, 7 by
            default); null while it is kept.
        created_at:
          type: string
          format: date-time
          description: Uploaded.
        job:
          type: object
          description: The record's analysis job.
          required: [id, state, href]
          properties:
            id:
              type: string
            state:
              $ref: '#/components/schemas/JobState'
            href:
              type: string
              example: /v1/jobs/01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f
        indicators:
          description: The first channel's indicators; null until analysed.
          anyOf:
            - $ref: '#/components/schemas/Indicators'
            - type: 'null'
        channels:
          type: array
          description: Analysed channels in `signal` order; empty until the analysis succeeds.
          items:
            $ref: '#/components/schemas/RecordChannel'
        links:
          type: object
          required: [self, spectra]
          properties:
            self:
              type: string
            spectra:
              type: string

    RecordList:
      type: object
      required: [asset, records, next_cursor]
      properties:
        asset:
          type: string
        records:
          type: array
          items:
            $ref: '#/components/schemas/Record'
        next_cursor:
          type: [string, 'null']
          description: Cursor of the next page; null on the last page.

    BaselinePatch:
      type: object
      additionalProperties: false
      required: [baseline]
      properties:
        baseline:
          type: boolean
          description: New baseline flag.

    TrendPoint:
      type: object
      additionalProperties: false
      required: [record_id, measured_at, label, baseline, value, iratio_percent, iratio_undefined]
      properties:
        record_id:
          type: string
        measured_at:
          type: string
          format: date-time
        label:
          type: [string, 'null']
        baseline:
          type: boolean
        value:
          type: [number, 'null']
          description: The indicator (RMS in signal units, the others dimensionless); null where undefined.
        iratio_percent:
          type: [number, 'null']
          description: IRatio (eq 14, %) against the baseline mean; null where undefined.
        iratio_undefined:
          type: [string, 'null']
          description: Why the IRatio is null; null when it has a value.
        values:
          type: object
          description: With several indicators, each one's value.
          additionalProperties:
            type: [number, 'null']
        iratios_percent:
          type: object
          description: With several indicators, each one's IRatio (%).
          additionalProperties:
            type: [number, 'null']

    Trend:
      type: object
      additionalProperties: false
      required: [asset, channel, channels, indicator, indicators, baseline, baselines, points]
      properties:
        asset:
          type: string
        channel:
          type: [string, 'null']
          description: Signal column; null when the asset has no analysed record.
        channels:
          type: array
          description: |
            Every analysed channel of the asset (any of them may be asked for with
            `channel`), in the order of their first appearance; the default channel is the
            first.
          items:
            type: string
        indicator:
          $ref: '#/components/schemas/IndicatorKey'
        indicators:
          type: array
          description: The indicators asked for, in order (the first is `indicator`).
          items:
            $ref: '#/components/schemas/IndicatorKey'
        baselines:
          type: object
          description: Each indicator's baseline statistics, as `baseline`.
          propertyNames:
            $ref: '#/components/schemas/IndicatorKey'
          additionalProperties:
            $ref: '#/components/schemas/TrendBaseline'
        baseline:
          $ref: '#/components/schemas/TrendBaseline'
        points:
          type: array
          description: One per analysed record, in measurement order.
          items:
            $ref: '#/components/schemas/TrendPoint'
        na4:
          type: array
          description: |
            NA4 of each record over the history up to it (dimensionless). Always present
            unless the request says `na4=false`.
          items:
            type: object
            additionalProperties: false
            required: [record_id, measured_at, value]
            properties:
              record_id:
                type: string
              measured_at:
                type: string
                format: date-time
              value:
                type: [number, 'null']

    TrendBaseline:
      type: object
      description: An indicator over the records marked as baseline.
      additionalProperties: false
      required: [records, count, mean, std]
      properties:
        records:
          type: integer
          description: Records marked as baseline (with this channel analysed).
        count:
          type: integer
          description: Baseline records with a defined value.
        mean:
          type: [number, 'null']
          description: X_0, the mean (null without values).
        std:
          type: [number, 'null']
          description: Sample standard deviation (n − 1; null below two values).

    Spectra:
      type: object
      description: |
        Spectra of one channel of a record, and (records analysed by this version) its
        waveforms over one revolution of the target: `angle_rad`, `time_s` (null without a
        sample rate), `asa`, `difference`, `residual`, `regular`.
      required: [amplitude, psd, order]
      properties:
        waveforms:
          type: object
          required: [angle_rad, time_s, asa, difference, residual, regular]
          properties:
            angle_rad:
              type: array
              items: {type: number}
            time_s:
              type: [array, 'null']
              items: {type: number}
            asa:
              type: array
              items: {type: number}
            difference:
              type: array
              items: {type: number}
            residual:
              type: array
              items: {type: number}
            regular:
              type: array
              items: {type: number}
            speed:
              $ref: '#/components/schemas/SpeedCurve'
        amplitude:
          description: |
            Single-sided amplitude spectrum of the raw signal (Hann, amplitude-corrected: a
            sine of amplitude A reads A; 50 % overlap, RMS averaging); null without a sample
            rate.
          anyOf:
            - type: object
              required: [frequency_hz, amplitude, bin_width_hz, segment_len, segments]
              properties:
                frequency_hz:
                  type: array
                  items: {type: number}
                  description: Bin frequencies (Hz).
                amplitude:
                  type: array
                  items: {type: number}
                  description: Peak amplitude per bin (signal units).
                bin_width_hz:
                  type: number
                  description: Bin spacing (Hz).
                segment_len:
                  type: integer
                  description: Segment length (samples).
                segments:
                  type: integer
                  description: Segments averaged.
            - type: 'null'
        psd:
          description: |
            Welch power spectral density of the raw signal (Hann, 50 % overlap, one-sided, so
            that Σ PSD·Δf = variance); null without a sample rate.
          anyOf:
            - type: object
              required: [frequency_hz, psd_per_hz, bin_width_hz, segment_len, segments]
              properties:
                frequency_hz:
                  type: array
                  items: {type: number}
                  description: Bin frequencies (Hz).
                psd_per_hz:
                  type: array
                  items: {type: number}
                  description: Density (signal units² / Hz).
                bin_width_hz:
                  type: number
                  description: Bin spacing (Hz).
                segment_len:
                  type: integer
                  description: Segment length (samples).
                segments:
                  type: integer
                  description: Segments averaged.
            - type: 'null'
        order:
          type: object
          description: Order spectrum of the ASA (no window, peak amplitude per integer order).
          required: [order, amplitude]
          properties:
            order:
              type: array
              items: {type: number}
              description: Orders 0..N/2 of the target shaft.
            amplitude:
              type: array
              items: {type: number}
              description: Peak amplitude (signal units).

    IndicatorKey:
      type: string
      enum: [rms_raw, rms, crest_factor, kurtosis, fm4, m6a, m8a, fm0, energy_ratio, na4]

    Indicators:
      type: object
      description: |
        Condition indicators of one record (paper eq 13), population central moments about
        the mean. `rms_raw` and `rms` are in the signal's units, the others dimensionless.
        Null where undefined (a vanishing denominator), with a warning.
      required: [rms_raw, rms, crest_factor, kurtosis, fm4, m6a, m8a, fm0, energy_ratio, na4]
      properties:
        rms_raw:
          type: [number, 'null']
          description: RMS of the raw channel over the whole record (signal units).
        rms:
          type: [number, 'null']
          description: RMS of the ASA, mean included (signal units).
        crest_factor:
          type: [number, 'null']
          description: max|ASA| / RMS(ASA).
        kurtosis:
          type: [number, 'null']
          description: m4/m2² of the ASA (Pearson, 3 for Gaussian noise).
        fm4:
          type: [number, 'null']
          description: m4/m2² of the difference signal.
        m6a:
          type: [number, 'null']
          description: m6/m2³ of the difference signal.
        m8a:
          type: [number, 'null']
          description: m8/m2⁴ of the difference signal.
        fm0:
          type: [number, 'null']
          description: Peak-to-peak(ASA) / Σ mesh-harmonic peak amplitudes.
        energy_ratio:
          type: [number, 'null']
          description: RMS(difference) / RMS(regular).
        na4:
          type: [number, 'null']
          description: |
            m4 of this record's residual / (mean residual variance of the asset's records up
            to it, in measurement order)².

    IRatios:
      type: object
      description: |
        IRatio (paper eq 14) = (X_i − X_0)/X_0 × 100 % per indicator (%), X_0 the mean of
        the indicator over the asset's baseline records of the same channel; null where
        undefined (see `iratio_undefined`).
      required: [rms_raw, rms, crest_factor, kurtosis, fm4, m6a, m8a, fm0, energy_ratio, na4]
      properties:
        rms_raw: {type: [number, 'null']}
        rms: {type: [number, 'null']}
        crest_factor: {type: [number, 'null']}
        kurtosis: {type: [number, 'null']}
        fm4: {type: [number, 'null']}
        m6a: {type: [number, 'null']}
        m8a: {type: [number, 'null']}
        fm0: {type: [number, 'null']}
        energy_ratio: {type: [number, 'null']}
        na4: {type: [number, 'null']}

    IRatioReasons:
      type: object
      description: |
        Why an IRatio is null, only for the null ones: no baseline records, the indicator
        undefined on every baseline record, a zero baseline mean, or the indicator
        undefined for this record.
      additionalProperties: false
      properties:
        rms_raw: {type: string}
        rms: {type: string}
        crest_factor: {type: string}
        kurtosis: {type: string}
        fm4: {type: string}
        m6a: {type: string}
        m8a: {type: string}
        fm0: {type: string}
        energy_ratio: {type: string}
        na4: {type: string}

    Peak:
      type: object
      description: One spectral peak.
      required: [spectrum, frequency_hz, order, amplitude, label, label_offset]
      properties:
        spectrum:
          type: string
          enum: [amplitude, order]
          description: '`amplitude` (spectrum of the raw channel, Hz) or `order` (order spectrum of the ASA).'
        frequency_hz:
          type: [number, 'null']
          description: Peak frequency (Hz); for order peaks order × mean target speed; null without a sample rate.
        order:
          type: [number, 'null']
          description: Peak order of the target shaft; for Hz peaks f / mean target speed.
        amplitude:
          type: number
          description: Peak amplitude (signal units, peak; scalloping-corrected for Hann).
        label:
          type: [string, 'null']
          description: |
            Nearest characteristic frequency or order within the resolution, e.g.
            `mesh_hz×2`, `mesh_order×1+1`, `planet_spin_hz×1`.
        label_offset:
          type: [number, 'null']
          description: Peak − labelled value (Hz for amplitude peaks, orders for order peaks).

    AsaReport:
      type: object
      description: How the synchronous average (ASA) was formed. Speeds and times are null without a sample rate.
      required:
        - target
        - encoder_shaft
        - source
        - ratio
        - revolutions
        - samples_per_rev
        - mean_speed_hz
        - min_speed_hz
        - max_speed_hz
        - encoder_mean_speed_hz
        - mean_period_target_samples
        - kinematics
        - mesh_order
        - mesh_order_is_integer
        - regular_orders
        - start_s
        - end_s
      properties:
        target:
          type: string
          enum: [sun, carrier, planet]
          description: Averaged shaft (`planet` = spin relative to the carrier).
        encoder_shaft:
          type: string
          enum: [sun, carrier]
          description: Shaft the encoder or nominal speed refers to.
        source:
          type: string
          enum: [pulses, pulse-times, angle, speed, period-estimated, period-nominal, order-tracked]
          description: Angle source (`order-tracked`, the angle tracked from the vibration without an encoder).
        ratio:
          type: number
          description: Target revolutions per encoder-shaft revolution (rev/rev).
        revolutions:
          type: integer
          description: Whole target revolutions averaged.
        samples_per_rev:
          type: integer
          description: N, points of the average per target revolution.
        mean_speed_hz:
          type: [number, 'null']
          description: Mean target speed over the averaged revolutions (Hz).
        min_speed_hz:
          type: [number, 'null']
          description: Slowest single target revolution (Hz).
        max_speed_hz:
          type: [number, 'null']
          description: Fastest single target revolution (Hz).
        encoder_mean_speed_hz:
          type: [number, 'null']
          description: Mean encoder-shaft speed (Hz).
        mean_period_target_samples:
          type: number
          description: Mean target revolution (samples).
        period_samples:
          type: number
          description: Estimated encoder-shaft period (samples); only without an encoder.
        period_nominal_samples:
          type: number
          description: The nominal period searched around (samples); only without an encoder.
        period_correlation:
          type: number
          description: Normalised autocorrelation at that period (1 = identical revolutions), or at one mesh period for the `mesh` method; only without an encoder.
        period_method:
          type: string
          enum: [autocorrelation, mesh, track]
          description: How the period was estimated; only when it was estimated (`track` for an order-tracked angle).
        period_mesh_samples:
          type: number
          description: The mesh period (samples) behind a `mesh` estimate.
        period_unrefined_samples:
          type: number
          description: The constant-period estimate (samples) before its refinement on the synchronous energy; only when the period was estimated.
        period_refinement_gain_percent:
          type: number
          description: Synchronous RMS gained by that refinement (percent of the unrefined period's); the refined period replaces the estimate only from 0.01 %.
        order_tracking:
          type: object
          description: The order tracking behind an `order-tracked` angle.
          additionalProperties: false
          required: [order, speed_range, band_snr_db, phase_jitter_rad, iterations, min_speed_hz, mean_speed_hz, max_speed_hz]
          properties:
            order:
              type: number
              description: The tracked order (orders of the encoder shaft).
            speed_range:
              type: number
              description: Relative half-width of the speed range searched around the nominal.
            band_snr_db:
              type: number
              description: The tracked order's band SNR (dB); tracking needs 10 dB.
            phase_jitter_rad:
              type: number
              description: Residual phase jitter of the tracked order (rad RMS); above 0.5 rad a warning.
            iterations:
              type: integer
              description: Demodulation iterations.
            min_speed_hz:
              type: [number, 'null']
              description: Slowest encoder-shaft speed of the tracked profile (Hz, means over one nominal revolution); null without a sample rate.
            mean_speed_hz:
              type: [number, 'null']
              description: Mean encoder-shaft speed of the tracked profile (Hz).
            max_speed_hz:
              type: [number, 'null']
              description: Fastest encoder-shaft speed of the tracked profile (Hz).
        pulses:
          type: integer
          description: Encoder pulses detected; only for pulse encoders.
        kinematics:
          type: string
          enum: [paper, given, mesh_order, unknown]
          description: |
            What the options said of the gearbox: `paper` (`gearbox=paper`), `given` (all of
            `zs`, `zp`, `zr`, `planets`), `mesh_order` (a mesh order alone) or `unknown`
            (the regular signal found in the data: `dominant_orders`).
        mesh_order:
          type: [number, 'null']
          description: Mesh events per target revolution (events/rev); null for an unknown gearbox.
        mesh_order_is_integer:
          type: boolean
          description: Whether the mesh is synchronous with the target (true for an unknown gearbox, whose regular orders are integers).
        regular_orders:
          type: integer
          description: Order bins removed from the difference signal.
        dominant_orders:
          type: object
          description: |
            Only for an unknown gearbox: the synchronous orders standing `threshold_db` above
            the order spectrum's running median over ±`floor_half_width` orders, at most
            `max_orders` of them (those standing highest), removed as the regular signal
            (each with `sidebands` orders on either side).
          additionalProperties: false
          required: [orders, threshold_db, floor_half_width, max_orders, above_threshold]
          properties:
            orders:
              type: array
              description: The orders removed, ascending.
              items:
                type: object
                additionalProperties: false
                required: [order, amplitude, floor]
                properties:
                  order:
                    type: integer
                    description: Shaft order (cycles per target revolution).
                  amplitude:
                    type: number
                    description: Its peak amplitude in the average (signal units).
                  floor:
                    type: number
                    description: The floor there, the running median of the order spectrum (signal units).
            threshold_db:
              type: number
              description: How far above its floor an order had to stand (dB).
            floor_half_width:
              type: integer
              description: Half-width of the running median (orders).
            max_orders:
              type: integer
              description: The most orders taken.
            above_threshold:
              type: integer
              description: Orders that stood above the threshold, before that cap.
        start_s:
          type: [number, 'null']
          description: Time of the first averaged sample (s).
        end_s:
          type: [number, 'null']
          description: Time of the last averaged sample (s).

    RecordReport:
      type: object
      description: |
        The record object: the analysis of one signal column of one upload, as
        `motorgear analyze --json` prints it (without spectra and waveforms, which the
        service stores separately). NA4 and IRatio are computed against the asset's history
        when the analysis finishes, with this record placed at its `measured_at`.
      required:
        - file
        - channel
        - baseline
        - samples
        - fs_hz
        - duration_s
        - asa
        - indicators
        - iratio_percent
        - iratio_undefined
        - peaks
        - warnings
      properties:
        file:
          type: string
          description: |
            The upload's label (`upload.csv` when none was given); for a simulation its
            `label` (default `simulation <scenario name>`).
        channel:
          type: string
          description: Signal column.
        baseline:
          type: boolean
          description: Whether the record was marked as baseline when analysed.
        samples:
          type: integer
          description: Data rows (samples).
        fs_hz:
          type: [number, 'null']
          description: Sample rate (Hz), from `fs` or the time column; null when unknown.
        duration_s:
          type: [number, 'null']
          description: samples / fs (s); null when fs is unknown.
        asa:
          $ref: '#/components/schemas/AsaReport'
        indicators:
          $ref: '#/components/schemas/Indicators'
        iratio_percent:
          $ref: '#/components/schemas/IRatios'
        iratio_undefined:
          $ref: '#/components/schemas/IRatioReasons'
        peaks:
          type: array
          description: Largest peaks of the amplitude spectrum (Hz) and of the ASA's order spectrum.
          items:
            $ref: '#/components/schemas/Peak'
        warnings:
          type: array
          description: Suspected missing pulses, non-synchronous mesh, undefined indicators; without an encoder, a period method's fallback and a speed that drifts along the record.
          items:
            type: string

    EncoderKind:
      type: string
      enum: [pulses, pulse-times, angle, speed]
      default: pulses
      description: |
        `pulses` a pulse waveform (`ppr` per revolution); `pulse-times` pulse instants (s),
        one per row, only in a separate encoder file; `angle` shaft angle (rad); `speed`
        shaft speed (Hz).

    EncoderShaft:
      type: string
      enum: [sun, carrier]
      default: sun
      description: '`sun` the sun (input) shaft; `carrier` the carrier (output) shaft.'

    Target:
      type: string
      enum: [encoder, sun, carrier, planet]
      default: encoder
      description: |
        `encoder` the shaft the encoder is on; `sun`; `carrier`; `planet` a planet's spin
        relative to the carrier.

    SpeedCurve:
      type: object
      description: The order-tracked encoder-shaft speed against time (records analysed with an order-tracked angle and a sample rate).
      additionalProperties: false
      required: [time_s, speed_hz]
      properties:
        time_s:
          type: array
          items: {type: number}
          description: Time of each point (s).
        speed_hz:
          type: array
          items: {type: number}
          description: Encoder-shaft speed (Hz), the mean over one nominal revolution centred there.

    Gearbox:
      type: string
      enum: [paper]
      description: |
        A preset stage: `paper`, the paper's PG1 (Z_s 13, Z_p 24, Z_r 62, four planets).
        Without it (and without all four tooth and planet counts, or a `mesh_order`) the
        gearbox is unknown.
    PeriodMethod:
      type: string
      enum: [auto, autocorrelation, mesh, track]
      default: auto
      description: |
        `mesh` the mesh period (autocorrelation at one mesh period, refined on the mesh's
        lines) times the mesh order per encoder-shaft revolution; needed when the mesh
        dominates and is not an integer order of the shaft (a planetary sun), where
        successive revolutions look most alike a whole number of mesh periods apart.
        `autocorrelation` successive revolutions. `track` the angle at every sample from the
        phase of the tracked order (tacholess order tracking), a constant period with a
        warning when it cannot track. `auto` mesh if the mesh clearly repeats, else
        autocorrelation (with a warning), and tracking when the speed varies along the
        record. Only without an encoder.

    AnalysisOptions:
      type: object
      description: |
        Every option of an analysis, the multipart `options` part (JSON). Field names are
        the CLI flags in snake_case and the upload's query parameters; omitted fields take
        the defaults. Unknown fields and `encoder_file` (set by the server from the
        `encoder` part) are rejected with 400; contradictions with 422. Give exactly one
        shaft reference: `encoder` (with `encoder_kind`, `ppr`), or `shaft_hz`, or
        `period_samples`.
      additionalProperties: false
      required: [signal]
      properties:
        signal:
          type: array
          minItems: 1
          items:
            type: string
          description: Vibration column(s) to analyse (each gives one record object).
          example: [a1]
        time:
          type: [string, 'null']
          description: Time column (s); uniform sampling required. Excludes `fs`.
        fs:
          type: [number, 'null']
          exclusiveMinimum: 0
          maximum: 1000000000
          description: Sample rate (Hz) when there is no time column.
        encoder:
          type: [string, 'null']
          description: Encoder column (in the signal file, or in the `encoder` part).
        encoder_kind:
          description: How the encoder encodes motion (default `pulses`).
          anyOf:
            - $ref: '#/components/schemas/EncoderKind'
            - type: 'null'
        encoder_time:
          type: [string, 'null']
          default: time
          description: |
            Time column (s) of the `encoder` part (default `time`; unused for
            `pulse-times`). Its clock is the signal's: t = 0 at the first signal row with
            `fs`, the signal's time column otherwise.
        ppr:
          type: [integer, 'null']
          minimum: 1
          maximum: 1000000
          default: 1
          description: Pulses per revolution of a pulse encoder.
        shaft_hz:
          type: [number, 'null']
          exclusiveMinimum: 0
          maximum: 1000000
          description: No encoder; nominal speed (Hz) of the encoder shaft, the true period is estimated.
        period_samples:
          type: [number, 'null']
          exclusiveMinimum: 0
          maximum: 1000000000
          description: No encoder; nominal period (samples per encoder-shaft revolution), refined.
        period_tolerance:
          type: number
          minimum: 0
          exclusiveMaximum: 0.5
          default: 0.05
          description: Relative half-width (fraction) of the period search around the nominal (0 = use the nominal).
        period_method:
          $ref: '#/components/schemas/PeriodMethod'
        track_order:
          type: [number, 'null']
          exclusiveMinimum: 0
          maximum: 1000000
          description: No encoder, order tracking; the tracked order in orders of the encoder shaft (default the mesh order per encoder-shaft revolution).
        speed_range:
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 0.5
          default: 0.2
          description: No encoder, order tracking; relative half-width (fraction) of the speed range searched around the nominal speed.
        gearbox:
          $ref: '#/components/schemas/Gearbox'
        zs:
          type: integer
          minimum: 3
          description: Sun teeth Z_s (fewer than `zr`); with `zp`, `zr` and `planets`, or over `gearbox`'s.
        zp:
          type: integer
          minimum: 3
          description: Planet teeth Z_p.
        zr:
          type: integer
          minimum: 3
          description: Ring teeth Z_r.
        planets:
          type: integer
          minimum: 1
          description: Number of planets.
        encoder_shaft:
          $ref: '#/components/schemas/EncoderShaft'
        target:
          $ref: '#/components/schemas/Target'
        mesh_order:
          type: [number, 'null']
          exclusiveMinimum: 0
          maximum: 1000000
          description: Mesh events per target revolution (default from the kinematics).
        samples_per_rev:
          type: [integer, 'null']
          minimum: 8
          maximum: 4194304
          description: |
            Points per target revolution in the average, a power of two (default the next
            power of two at or above the longest revolution in samples).
        harmonics:
          type: [integer, 'null']
          minimum: 1
          description: Mesh harmonics removed (default all up to the Nyquist order).
        sidebands:
          type: integer
          minimum: 0
          default: 0
          description: Shaft-order sidebands removed on each side of each mesh harmonic.
        remove_shaft_orders:
          type: integer
          minimum: 0
          default: 0
          description: Shaft orders 1..N removed from the difference signal.
        spectrum_segment:
          type: [integer, 'null']
          minimum: 16
          maximum: 67108864
          description: Segment length (samples) of the amplitude spectrum (default min(record, 262144)).
        welch_segment:
          type: [integer, 'null']
          minimum: 16
          maximum: 67108864
          description: Segment length (samples) of the Welch PSD (default min(record, 4096)).
        max_frequency_hz:
          type: [number, 'null']
          exclusiveMinimum: 0
          maximum: 1000000000
          description: Highest frequency (Hz) kept in the stored amplitude spectrum and PSD (default the Nyquist frequency).
        peaks:
          type: integer
          minimum: 0
          maximum: 1000
          default: 10
          description: Peaks reported per spectrum.
        supply_hz:
          type: [number, 'null']
          exclusiveMinimum: 0
          maximum: 100000
          description: Supply frequency (Hz) of the driving motor, to label motor lines (eqs 10-12).
        poles:
          type: integer
          minimum: 2
          maximum: 200
          multipleOf: 2
          default: 4
          description: Motor poles P (an even number; poles, not pole pairs).
        rotor_bars:
          type: integer
          minimum: 1
          maximum: 10000
          default: 40
          description: Motor rotor bars R.
        delimiter:
          type: string
          minLength: 1
          maxLength: 1
          default: ','
          description: Field delimiter of the CSV files (one ASCII character other than a quote or newline).
      example:
        signal: [vib]
        fs: 20000
        encoder: enc
        encoder_kind: pulse-times
        ppr: 60
        target: planet

    # Simulations (POST /v1/simulations, GET /v1/simulations/{id}/series) and
    # GET /v1/mesh-stiffness.
    CampaignRequest:
      type: object
      description: |
        Body of `POST /v1/campaigns`: exactly one of `paper: true`, a non-empty `presets` or a
        non-empty `scenarios` (422 otherwise). Unknown members are a 400.
      additionalProperties: false
      oneOf:
        - required: [paper]
          properties:
            paper:
              const: true
            presets:
              maxItems: 0
            scenarios:
              maxItems: 0
        - required: [presets]
          properties:
            paper:
              const: false
            presets:
              minItems: 1
            scenarios:
              maxItems: 0
        - required: [scenarios]
          properties:
            paper:
              const: false
            presets:
              maxItems: 0
            scenarios:
              minItems: 1
      properties:
        paper:
          type: boolean
          default: false
          description: The paper's nine scenarios.
        presets:
          type: array
          default: []
          maxItems: 16
          items:
            type: string
            enum: [g0, g25, g50, g75, b0g0, b1g0, b1g25, b1g75, b0g25, b0g75]
          description: Presets to run, in table order (at most 16).
        scenarios:
          type: array
          default: []
          maxItems: 16
          items:
            $ref: '#/components/schemas/Scenario'
          description: Scenarios to run, in table order (names must differ; at most 16).
        duration_s:
          type: [number, 'null']
          exclusiveMinimum: 0
          maximum: 60
          default: null
          description: |
            Recorded duration of every scenario (s); null: 8 s for `paper` and `presets`
            (resolves the (1 ± 2s)f₁ sidebands), each scenario's own for `scenarios`.
        threads:
          type: [integer, 'null']
          minimum: 1
          maximum: 256
          default: null
          description: Accepted and ignored (each scenario is a job run on one worker's thread).
        spectrum_max_hz:
          type: [number, 'null']
          exclusiveMinimum: 0
          default: null
          description: Upper frequency of the returned spectra (Hz); null = 1000.
        priority:
          type: integer
          minimum: -100
          maximum: 100
          default: 0
          description: Queue priority, higher runs first (422 outside -100..100).

    CampaignRow:
      type: object
      description: One scenario of a table.
      required: [scenario, fm4, m6a, kurtosis, iratio_percent, iratio_reference, revolutions, paper]
      properties:
        scenario:
          type: string
        fm4:
          type: [number, 'null']
          description: FM4 of the difference signal (eq 13).
        m6a:
          type: [number, 'null']
          description: M6A of the difference signal (eq 13).
        kurtosis:
          type: [number, 'null']
          description: Kurtosis of the synchronous average (eq 13).
        iratio_percent:
          type: object
          description: IRatio (eq 14, %) of `fm4`, `m6a`, `kurtosis`; null where undefined.
          properties:
            fm4:
              type: [number, 'null']
            m6a:
              type: [number, 'null']
            kurtosis:
              type: [number, 'null']
        iratio_reference:
          type: [string, 'null']
          description: The reference scenario X₀ (the group's first healthy gear and cage).
        iratio_undefined:
          type: string
          description: Why the IRatio is null (no reference in the group).
        revolutions:
          type: integer
          description: Planet revolutions averaged.
        sun_speed_hz:
          type: [number, 'null']
          description: Mean sun speed over the averaged revolutions (Hz).
        motor:
          $ref: '#/components/schemas/MotorSignature'
        paper:
          description: The paper's values for this scenario (tables 3-5); null for a scenario that is not one of its nine.
          anyOf:
            - type: 'null'
            - type: object
              required: [fm4, m6a, kurtosis, table]
              properties:
                fm4:
                  type: number
                m6a:
                  type: number
                kurtosis:
                  type: number
                table:
                  type: integer
                  enum: [3, 4, 5]

    SpectralLine:
      type: object
      properties:
        frequency_hz:
          type: number
          description: Frequency (Hz).
        amplitude:
          type: number
          description: Amplitude (signal units, peak).
        order_of_rotor_speed:
          type: number
          description: Frequency over the rotor speed f_r.

    MotorSignature:
      type: object
      description: |
        What the motor's signals show (coupled scenarios): slip, the (1 ± 2s)f₁ sidebands
        and slot harmonics of the line current i_a against its fundamental, the speed
        ripple and the strongest electromagnetic torque lines.
      properties:
        rotor_speed_hz:
          type: number
          description: Mean rotor speed f_r (Hz).
        slip:
          type: number
          description: Slip s = 1 − p f_r/f₁.
        supply_hz:
          type: number
          description: Supply frequency f₁ (Hz).
        fundamental_a:
          type: number
          description: Line current at f₁ (A, peak).
        sideband_hz:
          type: array
          items:
            type: number
          description: (1 − 2s) f₁ and (1 + 2s) f₁ (Hz).
        sideband_db:
          type: array
          items:
            type: [number, 'null']
          description: |
            Their levels against the fundamental (dB); null when the record is too short to
            separate them from f₁ (2 s f₁ under three frequency bins).
        bin_width_hz:
          type: number
          description: Frequency resolution of the current spectrum (Hz).
        principal_slot_harmonic_hz:
          type: number
          description: R f_r − f₁ (Hz, eq 11).
        principal_slot_harmonic_db:
          type: number
          description: Its level against the fundamental (dB).
        upper_slot_harmonic_hz:
          type: number
          description: R f_r + f₁ (Hz), zero-sequence, absent from delta line currents.
        upper_slot_harmonic_db:
          type: number
          description: Its level against the fundamental (dB).
        speed_ripple:
          $ref: '#/components/schemas/SpectralLine'
        torque_lines:
          type: array
          items:
            $ref: '#/components/schemas/SpectralLine'
          description: The strongest torque lines above 1 Hz (up to `spectrum_max_hz`).

    CompactSpectrum:
      type: object
      description: An amplitude spectrum from 0 Hz (Hann, amplitude-corrected, one segment).
      properties:
        bin_width_hz:
          type: number
          description: Bin spacing (Hz).
        amplitude:
          type: array
          items:
            type: number
          description: Peak amplitude per bin (signal units).

    CampaignResult:
      type: object
      description: |
        The result of a `campaign` job (and of `motorgear campaign --json --details`).
      required: [coupled, decoupled, scenarios, threads, wall_s]
      properties:
        coupled:
          type: array
          description: Coupled scenarios (tables 3-4 analogues), in the given order.
          items:
            $ref: '#/components/schemas/CampaignRow'
        decoupled:
          type: array
          description: Decoupled scenarios (table 5 analogue).
          items:
            $ref: '#/components/schemas/CampaignRow'
        scenarios:
          type: array
          description: Per scenario, its simulation summary and spectra.
          items:
            type: object
            properties:
              scenario:
                type: string
              summary:
                $ref: '#/components/schemas/SimulationSummary'
              spectra:
                type: object
                description: |
                  `mesh_force_n` (the faulty planet's sun-planet mesh force, N), and for
                  coupled scenarios `current_a` (line current i_a), `torque_n_m`
                  (electromagnetic torque), `speed_hz` (motor speed), up to
                  `spectrum_max_hz`.
                additionalProperties:
                  $ref: '#/components/schemas/CompactSpectrum'
        threads:
          type: integer
          description: Worker threads used; the service's campaigns, the number of scenario jobs.
        wall_s:
          type: number
          description: Wall time (s).

    SimulationRequest:
      type: object
      description: |
        Body of `POST /v1/simulations`. Every member is optional: `{}` simulates the default
        (healthy) scenario. Unknown members are a 400.
      additionalProperties: false
      properties:
        preset:
          type: [string, 'null']
          enum: [g0, g25, g50, g75, b0g0, b1g0, b1g25, b1g75, b0g25, b0g75, null]
          default: null
          description: |
            A preset to start from (another value is a 422). Decoupled (table 5): `g0`
            healthy, `gN` a root crack of level N % on tooth 0 of planet 1 (index 0), sun
            driven at 14.911 Hz. Coupled with the induction motor on the 30 Hz supply
            (tables 3-4): `bKgN` with K broken rotor bars (bar 0) and the same cracks,
            `settle_s` 0.5. All at 35 % load (144.8 N m on the carrier). Not with `scenario`.
        scenario:
          description: |
            A scenario (members not given take their defaults); not with `preset`. A member
            that does not deserialise is a 422 with `field` `scenario`; a value out of range,
            one with `field` `scenario.` and the member's path (`scenario.gear.module_m`).
          default: null
          anyOf:
            - $ref: '#/components/schemas/Scenario'
            - type: 'null'
        set:
          type: object
          additionalProperties: true
          propertyNames:
            pattern: '^[a-z_][a-z0-9_]*(\.[a-z_][a-z0-9_]*)*$'
          default: {}
          description: |
            Overrides applied last, as the CLI's `--set`: dotted keys into the scenario
            document, values any JSON (`{"crack.level": 0.5, "gear.module_m": 0.003}`). An
            unknown key or a value of the wrong type is a 422 with `field` `set.<key>`.
          example:
            crack.level: 0.5
            operating.load_torque_n_m: 200
        asset:
          type: [string, 'null']
          pattern: '^[A-Za-z0-9_\-][A-Za-z0-9._\-]{0,127}$'
          default: null
          description: |
            Attach the simulated record to this asset (created if new): it then appears in
            the asset's records and trend. 1 to 128 letters, digits, `.`, `_` or `-`, not
            starting with `.` (400 otherwise).
        measured_at:
          type: [string, 'null']
          format: date-time
          default: null
          description: |
            Measurement time of the attached record, RFC 3339 (422 when malformed); default
            the time the request is received. Ignored without `asset`.
        baseline:
          type: boolean
          default: false
          description: Mark the attached record as a healthy baseline record.
        label:
          type: [string, 'null']
          maxLength: 256
          default: null
          description: |
            Label of the attached record, and the `file` of the record objects (default
            `simulation <scenario name>`; at most 256 characters).
        priority:
          type: integer
          minimum: -100
          maximum: 100
          default: 0
          description: Queue priority, higher runs first (422 outside -100..100).

    SimulationAccepted:
      description: |
        The simulation job, with the URL of its series and, when attached to an asset, the id
        of the record made of it.
      unevaluatedProperties: false
      allOf:
        - $ref: '#/components/schemas/JobFields'
        - type: object
          required: [series_url]
          properties:
            series_url:
              type: string
              description: The series (CSV) once the job has succeeded, `/v1/simulations/{id}/series`.
              example: /v1/simulations/01936f3e-8a4b-7c2d-9e1f-0a1b2c3d4e5f/series
            faulty_planet:
              type: integer
              minimum: 1
              description: |
                The planet (1-based, as in the column names) whose mesh forces carry the
                crack: the cracked one, else 1. Absent on a replay.
            record_id:
              type: string
              description: |
                The record (UUIDv7), `/v1/assets/{asset}/records/{record_id}`; only with
                `asset`, and absent on a replay.

    Scenario:
      type: object
      description: |
        A simulation scenario (also the `--scenario` file of `motorgear simulate`): tooth
        geometry and material, masses and supports, mesh stiffness tabulation, operating
        point, crack, duration and sampling. Every member has a default (the default
        scenario is the preset `g0` named `custom`); a document names only what it changes.
        Unknown members are errors. SI units throughout, named in the member names.
      additionalProperties: false
      properties:
        name:
          type: string
          default: custom
          description: Name (a preset's name, or the user's).
        gear:
          $ref: '#/components/schemas/GearParams'
        physics:
          $ref: '#/components/schemas/GearPhysics'
        mesh:
          $ref: '#/components/schemas/MeshStiffnessOptions'
        operating:
          $ref: '#/components/schemas/OperatingPoint'
        crack:
          description: A planet tooth root crack, or null (healthy).
          default: null
          anyOf:
            - $ref: '#/components/schemas/ToothCrack'
            - type: 'null'
        motor:
          description: |
            The induction motor driving the sun through a shaft (the coupled system), or
            null (decoupled: the sun driven as `operating.drive` says). When present, the
            motor sets the speed and `operating.drive`, `sun_speed_hz` and `sun_torque_n_m`
            are not used; the load stays `operating.load_torque_n_m`. Setting a member of an
            absent `motor` through `set` creates it with its defaults first.
          default: null
          anyOf:
            - $ref: '#/components/schemas/MotorScenario'
            - type: 'null'
        duration_s:
          type: number
          exclusiveMinimum: 0
          maximum: 60
          default: 3
          description: |
            Recorded duration (s). The service accepts up to 60 s (422 beyond; the CLI up to
            600 s); duration × sample rate at most 2e8 samples.
        settle_s:
          type: number
          minimum: 0
          maximum: 60
          default: 0.2
          description: Simulated time before recording (s), so the start transient decays.
        sample_rate_hz:
          type: number
          minimum: 100
          maximum: 1000000
          default: 20000
          description: Output sample rate (Hz).
        substeps:
          type: [integer, 'null']
          minimum: 1
          maximum: 4294967295
          default: null
          description: |
            Integration steps per output sample; null: chosen from the highest natural
            frequency of the linearised equations.
        anti_alias:
          type: boolean
          default: true
          description: |
            Low-pass every recorded signal (8th-order Butterworth at 0.35 × the sample rate)
            before sampling, as an acquisition system would. When on, at least 64 output
            samples are simulated before the record starts (the filter's warm-up), whatever
            `settle_s` says.

    GearParams:
      type: object
      description: |
        Design parameters of the single planetary stage (ring fixed). The defaults are the
        paper's PG1 (table 1: Z_s 13, Z_p 24, Z_r 62, four planets) with m = 2.5 mm, α = 20°,
        b = 25 mm, h_a* = 1, c* = 0.25, x_p = x_r = 0.10, x_s solved (≈ 0.447), steel. Every
        member has a default; unknown members are errors. Beyond the ranges given here, the
        derived geometry is checked (pointed tips, interference, clearances, assembly),
        naming the member to change.
      additionalProperties: false
      properties:
        sun_teeth:
          type: integer
          minimum: 6
          default: 13
          description: Sun teeth Z_s.
        planet_teeth:
          type: integer
          minimum: 6
          default: 24
          description: Planet teeth Z_p.
        ring_teeth:
          type: integer
          minimum: 10
          default: 62
          description: Ring teeth Z_r, at least Z_p + 4.
        n_planets:
          type: integer
          minimum: 1
          default: 4
          description: Number of planets N (at most Z_s + Z_r without `planet_angles_deg`).
        module_m:
          type: number
          exclusiveMinimum: 0
          default: 0.0025
          description: Module m (m).
        pressure_angle_deg:
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 45
          default: 20
          description: Reference pressure angle α (degrees).
        face_width_m:
          type: number
          exclusiveMinimum: 0
          default: 0.025
          description: Face width b (m).
        addendum_coefficient:
          type: number
          exclusiveMinimum: 0
          default: 1
          description: Addendum coefficient h_a* (dimensionless, in modules).
        clearance_coefficient:
          type: number
          minimum: 0
          default: 0.25
          description: Bottom clearance coefficient c* (dimensionless, in modules).
        x_sun:
          type: [number, 'null']
          default: null
          description: |
            Sun profile shift coefficient x_s (dimensionless); null: solved so the
            sun-planet operating centre distance equals the ring-planet one.
        x_planet:
          type: number
          default: 0.1
          description: Planet profile shift coefficient x_p (dimensionless).
        x_ring:
          type: number
          default: 0.1
          description: |
            Ring profile shift coefficient x_r (dimensionless; positive moves the cutter
            radially outwards, widening the ring's tooth space).
        planet_gap_coefficient:
          type: number
          minimum: 0
          default: 0.25
          description: |
            Minimum radial clearance between adjacent planets' tip circles (in modules);
            planet tips are shortened as far as needed to keep it.
        sun_bore_radius_m:
          type: number
          exclusiveMinimum: 0
          default: 0.007
          description: Sun bore radius r_int (m), inner radius of the sun blank.
        planet_bore_radius_m:
          type: number
          exclusiveMinimum: 0
          default: 0.01
          description: Planet bore radius r_int (m), inner radius of the planet blank.
        ring_outer_radius_m:
          type: number
          exclusiveMinimum: 0
          default: 0.0925
          description: Ring outer radius (m), outer radius of the ring blank (sets its inertia).
        youngs_modulus_pa:
          type: number
          exclusiveMinimum: 0
          default: 206000000000
          description: Young's modulus E (Pa).
        poisson_ratio:
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 0.5
          default: 0.3
          description: Poisson's ratio ν (dimensionless).
        density_kg_per_m3:
          type: number
          exclusiveMinimum: 0
          default: 7850
          description: Density (kg/m³).
        planet_angles_deg:
          type: [array, 'null']
          items:
            type: number
          default: null
          description: |
            Planet angles ψ_n (degrees), carrier frame, in the sun's forward direction, one
            per planet; null: the assemblable angles 2πk_n/(Z_s + Z_r) nearest to equal
            spacing. Non-assemblable angles are accepted (flagged in the geometry).

    GearPhysics:
      type: object
      description: |
        Masses, supports and damping of the stage (the tooth geometry is in `GearParams`).
        Defaults: carrier 2 kg and 5e-3 kg m²; the sun's blank plus a 0.3 kg, 3e-5 kg m²
        share of its shaft; bearings and supports 1e8 N/m, ring torsional restraint 1e9 N/m
        (Lin & Parker 1999); mesh damping ratio 0.05, support damping ratio 0.02. Every member
        has a default; unknown members are errors. Stiffnesses, carrier mass and inertia must
        be positive and below 1e15.
      additionalProperties: false
      properties:
        carrier_mass_kg:
          type: number
          exclusiveMinimum: 0
          default: 2
          description: Carrier mass without the planets (kg).
        carrier_inertia_kg_m2:
          type: number
          exclusiveMinimum: 0
          default: 0.005
          description: Carrier polar moment of inertia (kg m²).
        sun_shaft_mass_kg:
          type: number
          minimum: 0
          default: 0.3
          description: Mass added to the sun's blank for its shaft (kg).
        sun_shaft_inertia_kg_m2:
          type: number
          minimum: 0
          default: 0.00003
          description: Inertia added to the sun's blank for its shaft (kg m²).
        sun_bearing_n_per_m:
          type: number
          exclusiveMinimum: 0
          default: 100000000
          description: Sun bearing stiffness, radial (N/m).
        carrier_bearing_n_per_m:
          type: number
          exclusiveMinimum: 0
          default: 100000000
          description: Carrier bearing stiffness, radial (N/m).
        ring_support_n_per_m:
          type: number
          exclusiveMinimum: 0
          default: 100000000
          description: Ring support stiffness to the housing, radial (N/m).
        ring_torsional_n_per_m:
          type: number
          exclusiveMinimum: 0
          default: 1000000000
          description: Ring torsional restraint in translational units, k_ru = K_θ / r_br² (N/m).
        planet_bearing_n_per_m:
          type: number
          exclusiveMinimum: 0
          default: 100000000
          description: Planet bearing stiffness, radial and tangential (N/m).
        mesh_damping_ratio:
          type: number
          minimum: 0
          maximum: 1
          default: 0.05
          description: Mesh damping ratio ζ_m (dimensionless); c = 2 ζ_m √(k̄ m_e), m_e the pair's equivalent mass.
        support_damping_ratio:
          type: number
          minimum: 0
          maximum: 1
          default: 0.02
          description: Support damping ratio ζ_b (dimensionless); c = 2 ζ_b √(k m) with the supported body's mass.

    MeshStiffnessOptions:
      type: object
      description: |
        How the mesh stiffness is tabulated. Every member has a default; unknown members are
        errors. Apart from the upper bounds, these are checked when the job runs (the job
        fails with error kind `invalid`).
      additionalProperties: false
      properties:
        table_points:
          type: integer
          minimum: 16
          maximum: 1000000
          default: 256
          description: |
            Points of the single-pair stiffness tables over the path of contact (linear
            interpolation between them).
        crack_slices:
          type: integer
          minimum: 1
          maximum: 10000
          default: 40
          description: Slices of the face width for the cracked tooth (slice method).
        spacing_errors_m:
          type: array
          items:
            type: number
            minimum: 0
          default: []
          description: |
            Spacing error E_j (m, ≥ 0: the gap the pair must close before it carries load)
            of the pair in which planet tooth j is engaged, one per planet tooth (Z_p values),
            or empty for none (eq 7).
        nominal_force_n:
          type: number
          exclusiveMinimum: 0
          default: 1100
          description: |
            Line-of-action force F (N) used in eq 7 for the tabulated stiffness (only matters
            with spacing errors).
        tooth_errors:
          anyOf:
            - $ref: '#/components/schemas/ToothErrors'
            - type: 'null'
          default: null
          description: |
            Manufacturing errors of every tooth flank of the sun, the planets and the ring,
            drawn for an ISO 1328-1 accuracy grade: each pair in contact then carries
            k_j (δ − e_j) while δ > e_j, e_j the sum of its two flanks' position (cumulative
            pitch) and profile slope errors (m). `null` = ideal teeth. Not together with a
            non-empty `spacing_errors_m`.

    ToothErrors:
      type: object
      additionalProperties: false
      required: [iso_grade]
      properties:
        iso_grade:
          type: number
          minimum: 1
          maximum: 11
          description: |
            ISO 1328-1 accuracy grade (flank tolerance class), 1 finest; the single pitch
            and profile slope tolerances grow by √2 per grade and are read as ±2σ of the
            deviations.
        seed:
          type: integer
          minimum: 0
          default: 0
          description: Seed of the random deviations; the same seed gives the same gear.

    SunDrive:
      type: string
      enum: [speed, torque]
      default: speed
      description: |
        How the sun is driven: `speed` turns it at exactly `sun_speed_hz` (the paper's
        "decoupled with motor": the gear alone, driven directly); `torque` applies a
        constant torque `sun_torque_n_m`, and the stage settles where the carrier load (with
        its viscous part) balances it.

    MotorScenario:
      type: object
      description: |
        The motor of a coupled scenario. The run starts from the steady state the equivalent
        circuit of the same geometry predicts for the load (slip, speed), magnetises the
        motor at that constant speed for 0.3 s, then runs motor and gear together for
        `settle_s` before recording. Every member has a default; unknown members are errors.
      additionalProperties: false
      properties:
        design:
          $ref: '#/components/schemas/MotorDesign'
        supply:
          $ref: '#/components/schemas/Supply'
        bar_faults:
          type: array
          default: []
          description: |
            Broken or partially broken rotor bars (empty: healthy cage). A bar listed twice,
            a bar index out of range, or all bars broken are a 422.
          items:
            $ref: '#/components/schemas/BarFault'
        shaft:
          $ref: '#/components/schemas/ShaftParams'

    Supply:
      type: object
      description: The three-phase supply (balanced, sinusoidal).
      additionalProperties: false
      properties:
        frequency_hz:
          type: number
          exclusiveMinimum: 0.5
          maximum: 400
          default: 30
          description: Supply frequency f₁ (Hz); the paper runs the motor at 30 Hz.
        line_voltage_v:
          type: [number, 'null']
          exclusiveMinimum: 0
          default: null
          description: |
            Line voltage (V rms, at most three times the rated voltage); null: the rated
            voltage scaled by f₁/f_rated (constant V/f: 249 V at 30 Hz).

    BarFault:
      type: object
      description: One damaged rotor bar.
      additionalProperties: false
      required: [bar]
      properties:
        bar:
          type: integer
          minimum: 0
          description: Bar index, 0 to R−1 (bar j lies between rotor teeth j−1 and j).
        resistance_factor:
          type: [number, 'null']
          minimum: 1
          default: null
          description: |
            Resistance multiplier of a partially broken bar; absent or null: broken (open
            circuit, handled exactly as a constraint). A factor so large that the rotor
            equations would need more than 64 integration substeps per output sample is
            refused with the advice to declare the bar broken.

    ShaftParams:
      type: object
      description: |
        The torsional shaft between the motor rotor and the sun:
        T_sh = k_sh (θ_m − θ_s) + c_sh (θ̇_m − θ̇_s).
      additionalProperties: false
      properties:
        stiffness_n_m_per_rad:
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 1000000000
          default: 20000
          description: Torsional stiffness k_sh (N m/rad).
        damping_ratio:
          type: number
          minimum: 0
          maximum: 5
          default: 0.05
          description: Damping ratio against the sun's inertia, c_sh = 2 ζ √(k_sh J_sun).

    MotorDesign:
      type: object
      description: |
        Geometry, winding, materials and rating of the induction motor; every circuit
        parameter of the permeance network is derived from these (see the README's motor
        section). The defaults are a consistent 11 kW, 415 V, 50 Hz, 4-pole, 48-slot/40-bar
        delta design in IEC 160M proportions (paper table 2). Every member has a default;
        unknown members are errors; out-of-range or inconsistent values (no yoke left, a
        slot wider than its pitch, a slot count that is not a multiple of 3 × poles...) are a
        422 with `field` naming `motor.design.<member>`.
      additionalProperties: false
      properties:
        rated_power_w:
          type: number
          default: 11000.0
          description: 'Rated output power (W), for the per-unit load and reports.'
        rated_voltage_v:
          type: number
          default: 415.0
          description: 'Rated line voltage (V rms).'
        rated_frequency_hz:
          type: number
          default: 50.0
          description: 'Rated supply frequency (Hz).'
        connection:
          type: string
          enum: [delta, star]
          default: delta
          description: 'Phase connection. `delta`: each phase across two lines (the rig runs in delta); `star`: isolated neutral.'
        poles:
          type: integer
          minimum: 1
          default: 4
          description: 'Number of poles P (2 p).'
        stator_slots:
          type: integer
          minimum: 1
          default: 48
          description: 'Stator slots (= stator teeth) S.'
        rotor_bars:
          type: integer
          minimum: 1
          default: 40
          description: 'Rotor bars (= rotor teeth = rotor loops) R.'
        conductors_per_slot:
          type: integer
          minimum: 1
          default: 24
          description: 'Conductors per stator slot (both layers together).'
        coil_pitch_slots:
          type: integer
          minimum: 1
          default: 10
          description: 'Coil pitch in slots (full pitch = S/P).'
        bore_diameter_m:
          type: number
          default: 0.165
          description: 'Stator bore diameter (m).'
        stator_outer_diameter_m:
          type: number
          default: 0.26
          description: 'Stator outer diameter (m).'
        stack_length_m:
          type: number
          default: 0.15
          description: 'Axial stack length (m).'
        air_gap_m:
          type: number
          default: 0.0005
          description: 'Radial air gap (m).'
        stator_slot_depth_m:
          type: number
          default: 0.02
          description: 'Stator slot depth below the opening (m).'
        stator_slot_width_m:
          type: number
          default: 0.0062
          description: 'Stator slot width (m, mean).'
        stator_slot_opening_m:
          type: number
          default: 0.003
          description: 'Stator slot opening width at the bore (m).'
        stator_slot_opening_depth_m:
          type: number
          default: 0.001
          description: 'Depth of the stator slot opening (tooth tip height, m).'
        rotor_bar_depth_m:
          type: number
          default: 0.018
          description: 'Rotor bar (slot) depth (m).'
        rotor_bar_width_m:
          type: number
          default: 0.006
          description: 'Rotor bar width (m).'
        rotor_slot_opening_m:
          type: number
          default: 0.0015
          description: 'Rotor slot opening at the rotor surface (m).'
        rotor_slot_opening_depth_m:
          type: number
          default: 0.0008
          description: 'Depth of the rotor slot opening (m).'
        shaft_diameter_m:
          type: number
          default: 0.055
          description: 'Shaft diameter (m).'
        iron_relative_permeability:
          type: number
          default: 3000.0
          description: 'Relative permeability of the laminations (linear iron).'
        copper_resistivity_ohm_m:
          type: number
          default: 2.1e-08
          description: 'Resistivity of the stator copper at operating temperature (Ω m).'
        conductor_area_m2:
          type: number
          default: 2e-06
          description: 'Cross-section of one stator conductor (m²).'
        end_winding_length_m:
          type: number
          default: 0.13
          description: 'Length of one end-winding overhang per coil side (m).'
        end_winding_permeance_factor:
          type: number
          default: 0.3
          description: 'Permeance factor of the end-winding leakage (dimensionless, about 0.3 for double-layer windings).'
        cage_conductivity_s_per_m:
          type: number
          default: 22000000.0
          description: 'Conductivity of the cage (S/m; die-cast aluminium hot).'
        bar_overhang_m:
          type: number
          default: 0.005
          description: 'Bar overhang beyond the stack at each end (m).'
        end_ring_width_m:
          type: number
          default: 0.018
          description: 'End-ring axial width (m).'
        end_ring_height_m:
          type: number
          default: 0.016
          description: 'End-ring radial height (m).'
        end_ring_segment_inductance_h:
          type: number
          default: 8e-09
          description: 'Leakage inductance of one end-ring segment between two bars (H).'
        steel_density_kg_m3:
          type: number
          default: 7800.0
          description: 'Lamination and shaft density (kg/m³), for the rotor inertia.'
        extra_rotor_inertia_kg_m2:
          type: number
          default: 0.005
          description: 'Extra rotor inertia (fan, shaft extension; kg m²) added to the computed one.'

    OperatingPoint:
      type: object
      description: |
        The operating point. The defaults are the paper's (section 4): the motor, and so the
        sun, at 14.911 Hz, and 35 % of the rated output torque, 144.8 N m, on the carrier.
        Every member has a default; unknown members are errors.
      additionalProperties: false
      properties:
        drive:
          $ref: '#/components/schemas/SunDrive'
        sun_speed_hz:
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 300
          default: 14.911
          description: 'Sun speed (Hz): prescribed for `speed`, the initial speed for `torque`.'
        sun_torque_n_m:
          type: [number, 'null']
          default: null
          description: |
            Torque on the sun (N m) for the `torque` drive; null: the torque that balances
            the load at `sun_speed_hz`.
        load_torque_n_m:
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 100000
          default: 144.8
          description: Load torque on the carrier (N m), opposing its rotation (contact needs a load).
        load_damping_n_m_s:
          type: number
          minimum: 0
          default: 20
          description: |
            Viscous part of the load (N m s/rad) about the nominal carrier speed: makes the
            torque drive speed-stable.

    ToothCrack:
      type: object
      description: |
        A root crack on one planet tooth: a straight crack from the root at angle ν to the
        tooth centre-line, depth q(z) = q₀ √(1 − z/W_c) (or q₀, `profile: uniform`) over the
        cracked part W_c = level · L of the face width, q₀ = depth_ratio · q_max, q_max =
        h_root / sin ν. Every member
        has a default; unknown members are errors. Effective when level > 0 and depth_ratio
        > 0.
      additionalProperties: false
      properties:
        planet:
          type: integer
          minimum: 0
          default: 0
          description: Planet carrying the crack (0-based; below `n_planets`).
        tooth:
          type: integer
          minimum: 0
          default: 0
          description: Cracked tooth of that planet (0-based planet tooth index; below `planet_teeth`).
        level:
          type: number
          minimum: 0
          maximum: 1
          default: 0
          description: "Crack level (fraction): cracked fraction of the face width, W_c / L (the paper's measure)."
        depth_ratio:
          type: number
          minimum: 0
          maximum: 1.8
          default: 0.5
          description: |
            Crack depth at the cracked face relative to q_max (fraction; 1 puts the tip on
            the centre-line): below 1 for the `section` model, up to 1.8 for `fracture`
            (the tip at 90 % of the root thickness).
        angle_deg:
          type: number
          exclusiveMinimum: 0
          exclusiveMaximum: 90
          default: 45
          description: ν, the crack's angle to the tooth centre-line (degrees).
        model:
          type: string
          enum: [section, fracture]
          default: section
          description: |
            How the crack softens the tooth. `section`: the remaining section of Tian's
            model (A and I cut at the crack), both meshes of the planet. `fracture`: the
            edge crack's local flexibility from fracture mechanics (Tada's factors, plane
            strain), open under the sun mesh's load and closed under the ring mesh's.
        profile:
          type: string
          enum: [parabolic, uniform]
          default: parabolic
          description: |
            The depth along the cracked part of the width: `parabolic`, q₀ √(1 − z/W_c)
            (Chen & Shao 2011), or `uniform`, q₀ over all of W_c.

    StiffnessStats:
      type: object
      description: Minimum, maximum and mean of a stiffness (N/m).
      required: [min_n_per_m, max_n_per_m, mean_n_per_m]
      properties:
        min_n_per_m:
          type: number
          description: Minimum (N/m).
        max_n_per_m:
          type: number
          description: Maximum (N/m).
        mean_n_per_m:
          type: number
          description: Mean (N/m).

    ComponentStiffness:
      type: object
      description: Component stiffnesses of one tooth (N/m); null where the compliance is zero (the ring's fillet).
      required: [bending_n_per_m, shear_n_per_m, axial_n_per_m, fillet_n_per_m]
      properties:
        bending_n_per_m:
          type: [number, 'null']
          description: Bending k_b (N/m).
        shear_n_per_m:
          type: [number, 'null']
          description: Shear k_s (N/m).
        axial_n_per_m:
          type: [number, 'null']
          description: Axial compression k_a (N/m).
        fillet_n_per_m:
          type: [number, 'null']
          description: Fillet foundation k_f (N/m).

    CrackReduction:
      type: object
      description: The stiffness loss caused by the crack while the cracked tooth is engaged (reductions are fractions).
      required:
        - crack
        - engagement_start_roll_rad
        - engagement_end_roll_rad
        - max_reduction
        - mean_reduction
        - single_tooth_zone_mean_reduction
        - single_tooth_zone_max_reduction
        - single_pair_max_reduction
      properties:
        crack:
          $ref: '#/components/schemas/ToothCrack'
        engagement_start_roll_rad:
          type: number
          description: Planet roll at which the cracked tooth enters this mesh (rad, in [0, 2π)).
        engagement_end_roll_rad:
          type: number
          description: Roll at which it leaves (rad; may exceed 2π).
        max_reduction:
          type: number
          description: Largest relative reduction of the total mesh stiffness, max(1 − K_cracked/K_healthy).
        mean_reduction:
          type: number
          description: Relative reduction of the mean total stiffness over the engagement.
        single_tooth_zone_mean_reduction:
          type: number
          description: |
            Mean relative reduction over the part of the engagement where the fewest pairs
            are in contact (the single-tooth zone when 1 < ε < 2).
        single_tooth_zone_max_reduction:
          type: number
          description: Largest relative reduction in that zone.
        single_pair_max_reduction:
          type: number
          description: Largest relative reduction of the cracked pair's own stiffness along the path.

    MeshStiffnessSummary:
      type: object
      description: Contact ratio, stiffness ranges, crack reduction and pitch-point terms of one mesh.
      required:
        - kind
        - planet
        - contact_ratio
        - mesh_period_roll_rad
        - path_length_m
        - single_pair
        - healthy
        - revolution
        - sainsot_in_range
        - pitch_point
        - crack
      properties:
        kind:
          type: string
          enum: [sun-planet, ring-planet]
          description: The mesh.
        planet:
          type: integer
          minimum: 0
          description: Planet index (0-based).
        contact_ratio:
          type: number
          description: Transverse contact ratio ε (dimensionless).
        mesh_period_roll_rad:
          type: number
          description: Mesh period in planet roll, 2π/Z_p (rad).
        path_length_m:
          type: number
          description: Length of the path of contact (m).
        single_pair:
          description: Healthy single-pair stiffness over the path of contact.
          allOf:
            - $ref: '#/components/schemas/StiffnessStats'
        healthy:
          description: Healthy total mesh stiffness over one mesh period.
          allOf:
            - $ref: '#/components/schemas/StiffnessStats'
        revolution:
          description: Total mesh stiffness over one planet revolution, crack included.
          allOf:
            - $ref: '#/components/schemas/StiffnessStats'
        sainsot_in_range:
          type: boolean
          description: Whether Sainsot's fillet-foundation fit range holds for the planet and (sun mesh) the sun.
        pitch_point:
          type: object
          description: Single-pair stiffness and its terms at the pitch point (healthy).
          required: [position_m, hertz_n_per_m, planet, mate, single_pair_n_per_m]
          properties:
            position_m:
              type: number
              description: Position of the pitch point along the path of contact (m).
            hertz_n_per_m:
              type: number
              description: Hertz contact stiffness k_h (N/m), once per pair.
            planet:
              description: Planet tooth terms.
              allOf:
                - $ref: '#/components/schemas/ComponentStiffness'
            mate:
              description: Sun or ring tooth terms (ring, no fillet term).
              allOf:
                - $ref: '#/components/schemas/ComponentStiffness'
            single_pair_n_per_m:
              type: number
              description: The healthy single-pair stiffness K_j (N/m), eq 6.
        crack:
          description: The crack's effect, when this planet carries an effective crack; null otherwise.
          anyOf:
            - $ref: '#/components/schemas/CrackReduction'
            - type: 'null'

    MeshStiffnessReport:
      type: object
      description: |
        The mesh stiffness of one planet's mesh over one planet revolution, as
        `GET /v1/mesh-stiffness` and `motorgear mesh-stiffness --json` give it.
      required: [pair, angle_rad, stiffness_n_per_m, summary]
      properties:
        pair:
          type: string
          enum: [sun-planet, ring-planet]
          description: The mesh.
        angle_rad:
          type: array
          items:
            type: number
          description: Planet roll relative to the carrier (rad), `points` evenly spaced values from 0 over one revolution.
        stiffness_n_per_m:
          type: array
          items:
            type: number
          description: Total mesh stiffness (N/m) at each roll (eq 7 over the pairs in contact).
        summary:
          $ref: '#/components/schemas/MeshStiffnessSummary'

    SimulationSummary:
      type: object
      description: What a simulation run produced besides the series.
      required:
        - scenario
        - geometry
        - sun_planet_mesh
        - ring_planet_mesh
        - modes
        - frequencies
        - step
        - samples
        - integration_wall_s
      properties:
        scenario:
          type: string
          description: The scenario's `name`.
        geometry:
          type: object
          description: |
            The stage geometry derived from `gear`: `params` (the `GearParams` used),
            `module_m` (m), `pressure_angle_rad` (rad), `face_width_m` (m),
            `youngs_modulus_pa` (Pa), `poisson_ratio`, `x_sun` (the sun profile shift used,
            solved or given), `centre_distance_m` (operating centre distance shared by both
            meshes, m), `tip_shortening_coefficient`, `planet_tip_reduction_m` (m),
            `ring_tip_enlargement_m` (m), `base_pitch_m` (m); per gear `sun`, `planet`, `ring`
            (teeth, profile shift, base/reference/tip/root/form radii in m, half tooth angle
            and fillet half-angle in rad, tip thickness in m, blank radii in m, `mass_kg`,
            `polar_inertia_kg_m2`); per mesh `sun_planet`, `ring_planet` (operating pressure
            angle in rad, pitch radii, path of contact and line of action lengths in m,
            contact ratio); `n_planets`, `planet_angles_rad` (rad), `assemblable`,
            `sun_mesh_phase` and `ring_mesh_phase` (mesh cycles), `min_planet_tip_gap_m` (m,
            null for one planet).
        sun_planet_mesh:
          description: The sun-planet mesh of the faulty planet (the cracked one, planet 1 when healthy).
          allOf:
            - $ref: '#/components/schemas/MeshStiffnessSummary'
        ring_planet_mesh:
          description: The ring-planet mesh of the same planet.
          allOf:
            - $ref: '#/components/schemas/MeshStiffnessSummary'
        modes:
          type: array
          description: |
            Natural frequencies of the linearised stage at mean mesh stiffness and zero
            carrier speed, ascending, one per distinct frequency. The gear stage alone: in
            coupled runs the motor rotor and the shaft are not included.
          items:
            type: object
            required: [frequency_hz, kind, multiplicity]
            properties:
              frequency_hz:
                type: number
                description: Mean frequency of the group (Hz); 0 for rigid-body modes.
              kind:
                type: string
                enum: [rigid, rotational, translational, planet, mixed]
                description: |
                  Lin & Parker 1999 mode type: `rigid` zero frequency, `rotational` central
                  members only rotate, `translational` they only translate, `planet` only the
                  planets move, `mixed` none of these.
              multiplicity:
                type: integer
                minimum: 1
                description: Number of modes with this frequency.
        frequencies:
          type: object
          description: Characteristic frequencies of the stage at the sun speed (paper eqs 8-9).
          required: [sun_hz, carrier_hz, planet_relative_hz, mesh_hz]
          properties:
            sun_hz:
              type: number
              description: Sun speed (Hz).
            carrier_hz:
              type: number
              description: Carrier speed (Hz).
            planet_relative_hz:
              type: number
              description: Planet spin relative to the carrier (Hz).
            mesh_hz:
              type: number
              description: Mesh frequency f_m (Hz), eq 8.
        step:
          type: object
          description: The integration step used.
          required: [max_natural_frequency_hz, substeps, step_s, omega_h]
          properties:
            max_natural_frequency_hz:
              type: number
              description: Highest natural frequency of the linearised equations (Hz).
            substeps:
              type: integer
              minimum: 1
              description: Integration steps per output sample.
            step_s:
              type: number
              description: Step h (s).
            omega_h:
              type: number
              description: ω_max h (dimensionless, rad).
        samples:
          type: integer
          description: Recorded samples (rows of the series).
        integration_wall_s:
          type: number
          description: Wall time of the integration (s).
        motor:
          description: The motor of a coupled run (null when decoupled).
          anyOf:
            - $ref: '#/components/schemas/MotorSummary'
            - type: 'null'

    MotorSummary:
      type: object
      description: What a coupled run's motor was and where it started.
      properties:
        line_voltage_v:
          type: number
          description: Supply line voltage (V rms).
        supply_frequency_hz:
          type: number
          description: Supply frequency f₁ (Hz).
        operating_point:
          type: object
          description: The start-up steady state the equivalent circuit predicts.
          properties:
            motor_torque_n_m:
              type: number
              description: Motor torque the load needs (N m).
            slip:
              type: number
              description: Slip.
            rotor_speed_hz:
              type: number
              description: Rotor speed (Hz).
        equivalent_circuit:
          type: object
          description: |
            The per-phase T circuit of the same geometry: `stator_resistance_ohm`,
            `stator_leakage_h`, `magnetising_h`, `rotor_resistance_ohm`, `rotor_leakage_h`
            (referred to the stator), `pole_pairs`.
          additionalProperties: true
        broken_bars:
          type: array
          items:
            type: integer
          description: Broken (open) bars.
        rotor_inertia_kg_m2:
          type: number
          description: Rotor inertia (kg m²).
        electrical_substeps:
          type: integer
          description: Runge-Kutta steps of the electrical equations per output interval.
        magnetise_s:
          type: number
          description: Magnetising time at constant speed before the run (s).
        table_wall_s:
          type: number
          description: Wall time to tabulate the permeance network's inductances (s).

    Simulation:
      type: object
      description: The simulation part of a simulation job's result.
      required: [summary, series]
      properties:
        summary:
          $ref: '#/components/schemas/SimulationSummary'
        series:
          type: object
          description: The recorded series (download it from `/v1/simulations/{id}/series`).
          required: [samples, columns]
          properties:
            samples:
              type: integer
              description: Rows (samples).
            columns:
              type: array
              description: The CSV columns, in order (see the series route for their meaning).
              items:
                type: object
                required: [name, unit]
                properties:
                  name:
                    type: string
                    description: CSV header name.
                    example: f_sp1
                  unit:
                    type: string
                    description: SI unit (`s`, `rad`, `N`, `m/s^2`, `Hz`, `m`, `N/m`, `N m`).
                    example: N

    SimulationChannelReport:
      type: object
      description: |
        The record object of one analysed channel of an unattached simulation: a
        `RecordReport` not placed in any asset's history, so `baseline` is false,
        `indicators.na4` is null, `iratio_percent` and `iratio_undefined` are empty objects,
        and the channel's `spectra` are included.
      required:
        - file
        - channel
        - baseline
        - samples
        - fs_hz
        - duration_s
        - asa
        - indicators
        - iratio_percent
        - iratio_undefined
        - peaks
        - warnings
        - spectra
      properties:
        file:
          type: string
          description: The request's `label` (default `simulation <scenario name>`).
        channel:
          type: string
          description: Signal column (`f_sp1..N`, `f_rp1..N`, `ring_ax`, `ring_ay`).
        baseline:
          type: boolean
          const: false
        samples:
          type: integer
          description: Data rows (samples).
        fs_hz:
          type: [number, 'null']
          description: Sample rate (Hz), from the time column.
        duration_s:
          type: [number, 'null']
          description: samples / fs (s).
        asa:
          $ref: '#/components/schemas/AsaReport'
        indicators:
          $ref: '#/components/schemas/Indicators'
        iratio_percent:
          type: object
          maxProperties: 0
          description: Empty (no history).
        iratio_undefined:
          type: object
          maxProperties: 0
          description: Empty (no history).
        peaks:
          type: array
          description: Largest peaks of the amplitude spectrum (Hz) and of the ASA's order spectrum.
          items:
            $ref: '#/components/schemas/Peak'
        warnings:
          type: array
          items:
            type: string
        spectra:
          $ref: '#/components/schemas/Spectra'

    SimulationResult:
      type: object
      description: |
        Result of a simulation job not attached to an asset: the simulation and one record
        object per analysed channel, in the order `f_sp1..N`, `f_rp1..N`, `ring_ax`,
        `ring_ay`.
      required: [simulation, records]
      properties:
        simulation:
          $ref: '#/components/schemas/Simulation'
        records:
          type: array
          items:
            $ref: '#/components/schemas/SimulationChannelReport'

    SimulationAnalysisResult:
      description: |
        Result of a simulation job attached to an asset: the analysis result of its record
        (as `JobResult`, NA4 and IRatio against the asset's history; spectra stored with the
        record, `/v1/assets/{asset}/records/{record_id}/spectra`) plus the simulation.
      allOf:
        - $ref: '#/components/schemas/JobResult'
        - type: object
          required: [simulation]
          properties:
            simulation:
              $ref: '#/components/schemas/Simulation'
