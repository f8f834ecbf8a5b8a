# The queue's test-only job kinds (`test-sleep`, `test-panic`, src/jobs/test_kinds.rs) and
# their route, which the server has only when it runs with MOTORGEAR_TEST_JOBS=1
# (src/api/mod.rs). The public openapi.yaml does not mention them; this overlay adds them to
# it for the tests that run such a server (tests/common/openapi_docs.rs merges the two:
# mappings key by key, lists appended, no value of openapi.yaml replaced).
paths:
  /v1/test-jobs:
    post:
      tags: [jobs]
      operationId: submitTestJob
      summary: Submit a test job (testing only)
      description: |
        Queues a `test-sleep` (sleeps `input.seconds`, 0 to 3600, reporting progress and
        honouring cancellation; with `input.fail_once_marker`, a file path on the server,
        the first attempt creates that file and fails transiently, to exercise retries) or
        `test-panic` (panics on purpose) job, to exercise the queue. Routed only when the
        server runs with `MOTORGEAR_TEST_JOBS=1`; otherwise the path does not exist (404,
        as any unknown path). An `Idempotency-Key` replays the first job for the same kind,
        input and priority (202 with `Idempotent-Replayed: true`) and is a 422 with a
        different body.
      parameters:
        - $ref: '#/components/parameters/IdempotencyKey'
      requestBody:
        required: true
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/TestJob'
            example:
              kind: test-sleep
              input:
                seconds: 2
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

  /v1/jobs/{id}/result:
    get:
      responses:
        '200':
          content:
            application/json:
              schema:
                anyOf:
                  - $ref: '#/components/schemas/TestSleepResult'

components:
  schemas:
    JobFields:
      properties:
        kind:
          enum: [test-sleep, test-panic]

    TestJob:
      type: object
      description: Body of `POST /v1/test-jobs`.
      additionalProperties: false
      required: [kind]
      properties:
        kind:
          type: string
          enum: [test-sleep, test-panic]
          description: The test kind (another value is a 422).
        input:
          description: 'Kind input, e.g. `{"seconds": 2}` for `test-sleep`.'
          default: null
        priority:
          type: integer
          minimum: -100
          maximum: 100
          default: 0
          description: Priority, higher runs first (422 outside -100..100).
        max_attempts:
          type: [integer, 'null']
          minimum: 1
          maximum: 20
          default: 3
          description: Attempts before a transient failure is final (422 outside 1..20).
        lane:
          type: [string, 'null']
          enum: [short, long, null]
          default: short
          description: The queue lane, to test the long-worker limit.

    TestSleepResult:
      type: object
      description: |
        Result of a `test-sleep` job (`{"seconds": s}`; `"fail_once_marker": PATH` fails
        the first attempt transiently; `"non_finite": true` makes the result hold a NaN, so
        the job fails with kind `non-finite`).
      required: [slept_s, input]
      properties:
        slept_s:
          type: number
          description: Seconds slept (s).
        input:
          description: The job's input, echoed.
