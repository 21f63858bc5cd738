openapi: 3.1.0
info:
  title: fieldtune
  version: 0.1.0
  summary: Live response-surface experiments - studies, designs, trials and the refitted model.
  description: |
    Every path is under /api/v1. Requests and responses are JSON (CSV for import/export, text for metrics).
    Errors are RFC 9457 problem details (application/problem+json) with the offending field as a JSON pointer.
    One rule for 400 against 422, the same for every field of every body: 400 when the body is not JSON (or not
    UTF-8, or holds NaN/Infinity) or not of the schema's shape - a wrong JSON type, an unknown field, a missing
    required field; 422 when it is well-formed and of the right shape but a value is invalid - out of its range,
    too long, empty where text is needed, not one of a string's allowed values, inconsistent with another field (low
    >= high), outside the region or the physical bounds. A bad query parameter or header (?archived=maybe,
    ?page_size=-1, a malformed If-Match) is always 400 invalid-parameter, naming it in `parameter`. Every problem
    found in a body is reported in one answer: `errors` lists each as {pointer, detail, type}; the problem's own
    type, status, detail and pointer are those of its first item (a 400 one when the body has any).
    Numbers: natural values are written as stored (a factor limit or a run's setting of 3.39 is 3.39), coded values
    are rounded to 12 significant digits (1, not 0.9999999999999994), and a number with an integral value is
    written as an integer wherever it appears (170, on create as on GET). The CSV export writes the shortest text
    that reads back to the stored value.
    Paging (AIP-158): GET /studies, /tokens and /studies/{id}/trials take ?page_size (at most 1000 are served; absent
    or 0: all, as without paging) and ?page_token (a next_page_token of the same listing with the same filters,
    otherwise 400) and answer next_page_token ("" on the last page). Tokens are opaque.
    HTTP: every GET also answers HEAD (the same status and headers, no body; 405 answers list both in Allow). A
    request with neither Content-Length nor Transfer-Encoding has an empty body (RFC 9112 section 6.3), answered at
    once. Conditional requests follow RFC 9110: If-Match compares strongly (a weak tag never matches; `*` matches
    the current version; a failed one is 412), If-None-Match weakly (W/"x" matches "x"; `*` and lists work).
    Authentication is a bearer token with a role: admin (studies, tokens) > field (submit and correct trials) > read.
    Reads can be opened to anyone with `fieldtune serve --open-reads`; writes never are.
    Connections: an idle or slow connection holds no worker. The request line and headers must arrive within
    `serve --header-timeout` (10 s from their first byte), the body at `--min-body-rate` bytes/s or more (500, counted
    after a first `--read-timeout`, 5 s, which is also the longest pause), the whole request within
    `--request-timeout` (60 s), else 408 and the connection is closed. A connection with no request under way is
    closed after `--keep-alive-timeout` (30 s). At most `--max-connections` (4096) are open at once, and
    `--max-connections-per-address` (256) from one client address; when a limit is reached the oldest idle connection
    is closed to make room, and with none idle the new connection gets 503 with Retry-After and is closed. Each flag
    also reads a FIELDTUNE_* variable (FIELDTUNE_HEADER_TIMEOUT, FIELDTUNE_MIN_BODY_RATE,
    FIELDTUNE_KEEP_ALIVE_TIMEOUT, FIELDTUNE_MAX_CONNECTIONS, FIELDTUNE_MAX_CONNECTIONS_PER_ADDRESS).
    Limits: a body over 1 MiB gets 413. After 20 failed bearer tokens from one address within 60 s
    (`--auth-failure-limit`, `--auth-failure-window`), further failures get 429 with Retry-After; valid tokens are
    never limited. Cross-origin calls are allowed only from the origin given to `serve --cors-origin`. Every response
    carries X-Content-Type-Options: nosniff, a Content-Security-Policy with frame-ancestors 'none',
    Referrer-Policy: no-referrer and X-Frame-Options: DENY.
  license:
    name: Proprietary
    identifier: LicenseRef-fieldtune
servers:
  - url: /api/v1
security:
  - bearer: []
tags:
  - name: system
    description: Health, metrics, this document, tokens and backups.
  - name: studies
    description: Studies, their designs and run sheets.
  - name: trials
    description: Results - submitted, corrected, excluded, imported and exported.
  - name: model
    description: The live model - analysis, optimum, suggestions, predictions, surfaces and events.
  - name: queue
    description: The work queue - runs claimed by clients for a lease (fieldtune tune).
paths:
  /health:
    get:
      tags: [system]
      operationId: getHealth
      summary: Liveness (no token needed).
      security: []
      responses:
        '200':
          description: >-
            The server is up. status is degraded while the latest write failed for the storage's sake (disk full:
            507, I/O error: 503, both with Retry-After); reads are still served and the next write that commits
            clears it.
          content:
            application/json:
              schema:
                type: object
                required: [status, version]
                properties:
                  status: {type: string, enum: [ok, degraded]}
                  version: {type: string}
                  fault_injection: {type: boolean, description: Only on a test server started with the fault VFS.}
        default: {$ref: '#/components/responses/Default'}
  /metrics:
    get:
      tags: [system]
      operationId: getMetrics
      summary: Prometheus metrics (requests, latency histogram, trials stored, commits, refits and refit time; connections accepted, refused, timed out, idle-closed and open; the work queue's fieldtune_run_claims_total, fieldtune_run_lease_expiries_total and fieldtune_run_leases_active). Role read.
      responses:
        '200':
          description: Prometheus text exposition format 0.0.4.
          content:
            text/plain:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /openapi.yaml:
    get:
      tags: [system]
      operationId: getOpenApi
      summary: This document (no token needed).
      security: []
      responses:
        '200':
          description: OpenAPI 3.1 YAML.
          content:
            application/yaml:
              schema: {type: string}
        default: {$ref: '#/components/responses/Default'}
  /me:
    get:
      tags: [system]
      operationId: getMe
      summary: The calling token's name and role (the dashboard's "signed in as" and which controls it shows). Role read.
      responses:
        '200':
          description: The token's name and role; with --open-reads and no token, name and role are anonymous.
          content:
            application/json:
              schema:
                type: object
                required: [name, role]
                properties:
                  name: {type: string}
                  role: {type: string, enum: [admin, field, read, anonymous]}
        '401': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /tokens:
    post:
      tags: [system]
      operationId: createToken
      summary: Create a bearer token. Role admin. The secret is returned once and stored only as a SHA-256 hash.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [name, role]
              properties:
                name: {type: string, minLength: 1, maxLength: 100}
                role: {$ref: '#/components/schemas/Role'}
      responses:
        '201':
          description: The new token, with its secret.
          content:
            application/json:
              schema:
                allOf:
                  - $ref: '#/components/schemas/Token'
                  - type: object
                    required: [token]
                    properties:
                      token: {type: string, description: The bearer secret. Shown only here.}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
    get:
      tags: [system]
      operationId: listTokens
      summary: List tokens (never their secrets), in id order, paged. Role admin.
      parameters:
        - $ref: '#/components/parameters/PageSize'
        - $ref: '#/components/parameters/PageToken'
      responses:
        '200':
          description: The tokens.
          content:
            application/json:
              schema:
                type: object
                required: [tokens, next_page_token]
                properties:
                  tokens:
                    type: array
                    items: {$ref: '#/components/schemas/Token'}
                  next_page_token: {$ref: '#/components/schemas/NextPageToken'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies:
    post:
      tags: [studies]
      operationId: createStudy
      summary: Create a study with factors, responses and a design; the design's runs are generated and stored. Role admin.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/NewStudy'}
      responses:
        '201':
          description: The study with its planned runs.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema:
                allOf:
                  - $ref: '#/components/schemas/Study'
                  - type: object
                    properties:
                      runs:
                        type: array
                        items: {$ref: '#/components/schemas/Run'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
    get:
      tags: [studies]
      operationId: listStudies
      summary: List studies in id order, paged (archived ones too with ?archived=true). Role read.
      parameters:
        - name: archived
          in: query
          description: true or false (the default); any other text is 400 invalid-parameter.
          schema: {type: boolean, default: false}
        - $ref: '#/components/parameters/PageSize'
        - $ref: '#/components/parameters/PageToken'
      responses:
        '200':
          description: The studies.
          content:
            application/json:
              schema:
                type: object
                required: [studies, next_page_token]
                properties:
                  studies:
                    type: array
                    items: {$ref: '#/components/schemas/Study'}
                  next_page_token: {$ref: '#/components/schemas/NextPageToken'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /designs:preview:
    post:
      tags: [studies]
      operationId: previewDesign
      summary: The runs POST /studies would store for these factors and this design, in standard order; nothing is stored. Role read.
      description: >-
        The factors and design of a POST /studies body, decoded and validated by the same code (the same problems,
        with the same pointers) and generated by the same design registry, so the answer's runs are exactly those the
        study then stores (run_order randomised with the same seed when asked). A run is outside_range when a
        setting leaves its factor's typed [low, high] (a CCD's axial runs for alpha > 1, unless inscribed).
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [factors, design]
              properties:
                factors:
                  type: array
                  minItems: 1
                  maxItems: 12
                  items: {$ref: '#/components/schemas/Factor'}
                design: {$ref: '#/components/schemas/Design'}
      responses:
        '200':
          description: The runs of the design.
          content:
            application/json:
              schema:
                type: object
                required: [design, n, outside_range, runs]
                properties:
                  design:
                    type: object
                    required: [type, blocks]
                    properties:
                      type: {type: string}
                      blocks: {type: integer}
                      alpha: {type: number, description: "A CCD's axial distance (before the inscribed scaling)."}
                      defining_relation: {type: string, description: 'A half fraction''s, e.g. "I = ABCDE".'}
                  n: {type: integer}
                  outside_range: {type: integer, description: The number of runs outside the typed ranges.}
                  runs:
                    type: array
                    items:
                      type: object
                      required: [std_order, run_order, block, settings, coded, outside_range]
                      properties:
                        std_order: {type: integer}
                        run_order: {type: integer}
                        block: {type: integer}
                        settings: {$ref: '#/components/schemas/Settings'}
                        coded: {$ref: '#/components/schemas/Settings'}
                        outside_range: {type: boolean}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    get:
      tags: [studies]
      operationId: getStudy
      summary: One study, with its current model version and number of active trials. Role read.
      responses:
        '200':
          description: The study.
          content:
            application/json:
              schema:
                allOf:
                  - $ref: '#/components/schemas/Study'
                  - type: object
                    properties:
                      model_version: {type: integer}
                      active_trials: {type: integer}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
    patch:
      tags: [studies]
      operationId: patchStudy
      summary: Rename, change notes, archive or unarchive. Studies are never deleted. Role admin.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              properties:
                name: {type: string, minLength: 1, maxLength: 200}
                notes: {type: string}
                archived: {type: boolean}
      responses:
        '200':
          description: The updated study.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Study'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/runs:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    get:
      tags: [studies]
      operationId: listRuns
      summary: The run sheet in run order, each run with its status (pending, done, excluded). Role read.
      responses:
        '200':
          description: The runs.
          content:
            application/json:
              schema:
                type: object
                required: [study_id, runs]
                properties:
                  study_id: {type: integer}
                  runs:
                    type: array
                    items: {$ref: '#/components/schemas/Run'}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
    post:
      tags: [studies]
      operationId: addRun
      summary: Append a run to the plan (an adopted suggestion, or a manual run). Role field.
      description: |
        The run gets std_order and run_order one past the largest and the last run's block, and is pending until a
        trial is posted with its run_id; GET /runs lists it with source "added" and its reason. It is not a design
        run: GET /suggestions never lists it as planned, and suggests nothing within the minimum distance of it while
        it is pending (once done it counts through its trials only).
        Settings are checked like a trial's: outside the design region (the planned runs' extent) needs
        allow_outside: true, and the added run then widens that extent. The same client_id (or Idempotency-Key
        header) again adds nothing and returns the run added the first time (200, Idempotent-Replayed: true).
      parameters:
        - name: Idempotency-Key
          in: header
          schema: {type: string, maxLength: 200}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/RunRequest'}
      responses:
        '201':
          description: The added run.
          headers:
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/AddedRun'}
        '200':
          description: A retry; the run added the first time, with its current status.
          headers:
            Location: {$ref: '#/components/headers/Location'}
            Idempotent-Replayed: {$ref: '#/components/headers/IdempotentReplayed'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/AddedRun'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/runs:claim:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    post:
      tags: [queue]
      operationId: claimRun
      summary: The work queue - claim the next run for a client (a crew, a rig's controller, fieldtune tune). Role field.
      description: |
        Atomically (one write on the store's single writer, so two concurrent claims never get the same run): the
        client's own unexpired claim if it holds one (200, own: true, its lease unchanged - a heartbeat extends it);
        else the first pending run in run order that nobody holds (design runs first, then added ones); else the top
        suggestion (GET /suggestions' first, for the study with every pending run kept as a pending point) is added
        to the plan as an added run with the suggestion's reason and claimed (201, added: true). The claim ends with
        a trial for the run (POST /trials with its run_id: the run is done, held by nobody; audited run.complete), a
        release (:release), or when its lease expires without a heartbeat: the run goes back to the pool (audited
        run.lease_expired; /metrics counts fieldtune_run_lease_expiries_total). One claim per client at a time.
        Audited run.claim (and run.create for an adopted suggestion).
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/LeaseRequest'}
      responses:
        '201':
          description: A new claim.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ClaimedRun'}
        '200':
          description: The client's own claim, asked for again.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ClaimedRun'}
        '400': {description: 'malformed-json, unknown-field, missing-field (/client), wrong-type', $ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {description: 'forbidden - the token''s role is read', $ref: '#/components/responses/Problem'}
        '404': {description: 'not-found - no such study', $ref: '#/components/responses/Problem'}
        '409': {description: 'conflict - the study is archived, or no pending run is free and nothing can be suggested (no response)', $ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {description: 'out-of-range (/lease_seconds outside 0.5..86400), invalid-value (an empty client)', $ref: '#/components/responses/Problem'}
        '503': {description: 'unavailable - the study changed under 8 attempts to adopt a suggestion (retry), or storage-unavailable', $ref: '#/components/responses/Problem'}
        '507': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/runs/{rid}:heartbeat:
    parameters:
      - $ref: '#/components/parameters/StudyId'
      - $ref: '#/components/parameters/RunId'
    post:
      tags: [queue]
      operationId: heartbeatRun
      summary: Extend the client's lease on a run it holds to now + lease_seconds. Role field.
      description: Not audited (heartbeats come every few seconds; the lease's end is on the run).
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/LeaseRequest'}
      responses:
        '200':
          description: The run with its new lease_expires_at.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ClaimedRun'}
        '400': {description: 'malformed-json, unknown-field, missing-field, wrong-type', $ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {description: 'forbidden - the token''s role is read', $ref: '#/components/responses/Problem'}
        '404': {description: 'not-found - no such study, or the run is not one of its runs', $ref: '#/components/responses/Problem'}
        '409': {description: 'claim-conflict - the client does not hold the run (state claimed_by_other, not_claimed or done; see ClaimConflict)', $ref: '#/components/responses/ClaimConflict'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {description: 'out-of-range (/lease_seconds), invalid-value (an empty client)', $ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Problem'}
        '507': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/runs/{rid}:release:
    parameters:
      - $ref: '#/components/parameters/StudyId'
      - $ref: '#/components/parameters/RunId'
    post:
      tags: [queue]
      operationId: releaseRun
      summary: Give a held run back to the pool (the next claim may take it). Role field.
      description: Audited run.release.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [client]
              properties:
                client: {type: string, minLength: 1, maxLength: 200}
      responses:
        '200':
          description: The run, now held by nobody.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/ClaimedRun'}
        '400': {description: 'malformed-json, unknown-field, missing-field, wrong-type', $ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {description: 'forbidden - the token''s role is read', $ref: '#/components/responses/Problem'}
        '404': {description: 'not-found - no such study, or the run is not one of its runs', $ref: '#/components/responses/Problem'}
        '409': {description: 'claim-conflict - the client does not hold the run', $ref: '#/components/responses/ClaimConflict'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {description: 'invalid-value - an empty client', $ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Problem'}
        '507': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/runs/{rid}:
    parameters:
      - $ref: '#/components/parameters/StudyId'
      - $ref: '#/components/parameters/RunId'
    delete:
      tags: [studies]
      operationId: removeRun
      summary: Take an added run that nobody ran off the sheet (an adopted suggestion that will not be run). Role field.
      description: >-
        Only a run added by POST /studies/{id}/runs (or a claim's adopted suggestion) with no trial naming it and no
        unexpired claim; a design run, a run with a trial (exclude the trial instead) or a claimed run is 409
        conflict with the reason in detail. Audited run.remove with the run's settings, reason and run order.
      responses:
        '200':
          description: The run as it was before it was removed.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/RemovedRun'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {description: 'forbidden - the token''s role is read', $ref: '#/components/responses/Problem'}
        '404': {description: 'not-found - no such study, or the run is not one of its runs', $ref: '#/components/responses/Problem'}
        '409': {description: 'conflict - a design run, a run with a trial, a claimed run, or the study is archived; the problem''s run_id and state say which', $ref: '#/components/responses/RunRemoveConflict'}
        '503': {$ref: '#/components/responses/Problem'}
        '507': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/trials:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    post:
      tags: [trials]
      operationId: addTrial
      summary: Submit a result. Durable when answered; the model is refitted before the answer. Role field.
      description: |
        The same client_id (or Idempotency-Key header) with the same body again stores nothing and returns the first
        trial (200, header Idempotent-Replayed: true); with a different body it stores nothing and answers 422
        idempotency-key-reused, the problem's trial_id naming the first trial. Settings outside the design region, or violating one of the study's constraints,
        need allow_outside: true and are flagged.
      parameters:
        - name: Idempotency-Key
          in: header
          schema: {type: string, maxLength: 200}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/TrialRequest'}
      responses:
        '201':
          description: The stored trial.
          headers:
            ETag: {$ref: '#/components/headers/TrialETag'}
            Location: {$ref: '#/components/headers/Location'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Trial'}
        '200':
          description: A retry with the same body; the trial stored the first time.
          headers:
            ETag: {$ref: '#/components/headers/TrialETag'}
            Location: {$ref: '#/components/headers/Location'}
            Idempotent-Replayed: {$ref: '#/components/headers/IdempotentReplayed'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Trial'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Problem'}
        '507': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
    get:
      tags: [trials]
      operationId: listTrials
      summary: Trials changed after a cursor (all with after=0), in id order, with the new cursor, paged. Role read.
      description: >-
        Pages (AIP-158) cut the trials changed after `after` in id order; a page token is valid with the same
        `after` only. `cursor` is the study's latest change on every page: read all pages, then poll with it.
      parameters:
        - name: after
          in: query
          schema: {type: integer, minimum: 0}
        - $ref: '#/components/parameters/PageSize'
        - $ref: '#/components/parameters/PageToken'
      responses:
        '200':
          description: The trials.
          content:
            application/json:
              schema:
                type: object
                required: [study_id, after, cursor, trials, next_page_token]
                properties:
                  study_id: {type: integer}
                  after: {type: integer}
                  cursor: {type: integer, description: 'Pass as ?after= to get only later changes.'}
                  trials:
                    type: array
                    items: {$ref: '#/components/schemas/Trial'}
                  next_page_token: {$ref: '#/components/schemas/NextPageToken'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/trials/{tid}:exclude:
    parameters:
      - $ref: '#/components/parameters/StudyId'
      - $ref: '#/components/parameters/TrialId'
    post:
      tags: [trials]
      operationId: excludeTrial
      summary: Exclude a trial from the model, with a reason (appended; nothing is deleted). Role field.
      description: >-
        Idempotent: excluding a trial that is already excluded changes nothing - 200 with the trial as it is, its
        version, ETag and exclusion_reason unchanged, and no new model version.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/Reason'}
      responses:
        '200':
          description: The trial's new state.
          headers:
            ETag: {$ref: '#/components/headers/TrialETag'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Trial'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/trials/{tid}:include:
    parameters:
      - $ref: '#/components/parameters/StudyId'
      - $ref: '#/components/parameters/TrialId'
    post:
      tags: [trials]
      operationId: includeTrial
      summary: Include an excluded trial again, with a reason. Role field.
      description: >-
        Idempotent: including a trial that is not excluded changes nothing - 200 with the trial as it is, its
        version and ETag unchanged, and no new model version.
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/Reason'}
      responses:
        '200':
          description: The trial's new state.
          headers:
            ETag: {$ref: '#/components/headers/TrialETag'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Trial'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/trials/{tid}:
    parameters:
      - $ref: '#/components/parameters/StudyId'
      - $ref: '#/components/parameters/TrialId'
    put:
      tags: [trials]
      operationId: correctTrial
      summary: Correct a trial (a new version pointing at the original). Needs If-Match with its version. Role field.
      parameters:
        - name: If-Match
          in: header
          required: true
          description: >-
            The trial's ETag ("3"), a list of them, or * for whatever version is current. Strong comparison - a weak
            W/"3" never matches; no current version listed is 412 stale-version, none at all 428.
          schema: {type: string, examples: ['"1"', '*']}
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/TrialCorrection'}
      responses:
        '200':
          description: The corrected trial.
          headers:
            ETag: {$ref: '#/components/headers/TrialETag'}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Trial'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '412': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '428': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/model:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    get:
      tags: [model]
      operationId: getModel
      summary: The live analysis of one response (the keys of `fieldtune analyze --format json`, plus version). Role read.
      parameters:
        - name: response
          in: query
          description: Response key; optional when the study has one response.
          schema: {type: string}
        - name: include
          in: query
          description: >-
            `diagnostics`: add the per-run diagnostics (one row per trial: actual, predicted, residual, leverage,
            studentized residuals, Cook's distance, DFFITS), which are otherwise null. They need a pass over every
            trial, so they are computed on the first request for a version and kept with it; everything else
            (coefficients, ANOVA, fit statistics, fit summary, canonical analysis) is the same with or without.
          schema: {type: string, enum: [diagnostics]}
        - name: family
          in: query
          description: >-
            Default: `quasibinomial` for a proportion - a response declared `kind: proportion`, or a `value` response
            with at least one active trial whose active trials all give successes out of attempts in this model
            version (a proportion by implication) - and `gaussian` for every other (a `value` response with no trial
            yet or a plain number among its trials, such as the seed paper's percentages, whose default stays the
            Design-Expert table). The data decide what an undeclared response is, per version: its default turns to
            `gaussian` only when a trial arrives as a plain number, which is exactly when its logit surface can no
            longer be fitted. `gaussian`: the least-squares analysis in Design-Expert's form, the pre-rendered body
            described here (ask for it explicitly for a proportion). `binomial` or `quasibinomial`: the logit
            surface of a proportion (successes out of attempts) with the same terms - Wald and Type III
            likelihood-ratio tests (analysis of deviance), deviance lack of fit, dispersion, deviance and McFadden
            R², the rate's optimum with its CI computed on the logit scale (inside 0..100 %), a separation report and
            `read_me`, the sentence on which analysis to read (quasibinomial is the one to read for a field success
            rate: its dispersion takes the run-to-run variation beyond binomial sampling into account). Fitted on the
            first request of a model version and kept with it (its own ETag); estimable false with a detail when a
            trial of the response is a number rather than counts. `include` applies to gaussian only. The
            quasi-binomial is the default rather than the binomial because field trials vary from run to run beyond
            binomial sampling; its estimates are the binomial ones and its intervals widen by the Pearson dispersion.
          schema: {type: string, enum: [gaussian, binomial, quasibinomial]}
        - name: If-None-Match
          in: header
          description: An ETag of this model (weak comparison), a list, or *; a match is 304.
          schema: {type: string}
        - name: Accept-Encoding
          in: header
          description: With gzip, the body is sent gzip-compressed (Content-Encoding gzip), compressed once per version.
          schema: {type: string}
      responses:
        '200':
          description: >-
            The analysis, or estimable false with what is missing. Rendered once per model version and representation;
            the refit after each trial costs the same whatever the number of trials (coefficients, ANOVA and fit
            statistics by O(p^2) updates), while PRESS, predicted R², adequate precision and the diagnostics, which
            need a pass over the trials, are computed on the first read of a version.
          headers:
            ETag: {$ref: '#/components/headers/ModelETag'}
            Vary: {schema: {type: string}}
          content:
            application/json:
              schema:
                description: The least-squares analysis (family gaussian), or the binomial surface (family binomial or quasibinomial).
                if: {required: [family]}
                then: {$ref: '#/components/schemas/BinomialModel'}
                else: {$ref: '#/components/schemas/Model'}
        '304':
          description: Not modified since the given ETag.
          headers:
            ETag: {$ref: '#/components/headers/ModelETag'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/optimum:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    get:
      tags: [model]
      operationId: getOptimum
      summary: Each response model's own optimum and the overall desirability over the region, with SE, CI, PI and flags. Role read.
      description: >-
        NLopt SLSQP multi-start from the design points and a fixed Halton set (deterministic). Goals, limits, weights
        and importance come from the study's responses; unset limits default to the observed range (Design-Expert),
        and `desirability.capped` says when such a limit caps a goal below what its model reaches. Answered from the
        model snapshot and kept per model version and options.
      parameters:
        - name: region
          in: query
          description: Overrides the study's region shape - the coded cube, or the sphere through the farthest planned run (a CCD's alpha); the study's constraints still apply.
          schema: {type: string, enum: [cube, sphere]}
        - name: m
          in: query
          description: New runs averaged in the prediction intervals (as POST /predict).
          schema: {type: integer, minimum: 1, maximum: 1000, default: 1}
        - name: confidence
          in: query
          description: Confidence level of the CI and PI (as POST /predict).
          schema: {type: number, minimum: 0.5, maximum: 0.999, default: 0.95}
        - name: family
          in: query
          description: >-
            Default: `quasibinomial` when every response of the study is a proportion in this model version (declared
            `kind: proportion`, or a `value` whose active trials are all successes out of attempts, at least one; as
            GET /model's default), else `gaussian`.
            `gaussian`: the least-squares models' optima and the desirability, as described here.
            `binomial` or `quasibinomial`: the optimum of each proportion response's rate on its logit surface (its
            maximum, the minimum for goal minimize) over the region, with the CI at `confidence` computed on the logit
            scale, so inside 0..100 %; responses whose trials are not all successes out of attempts are listed in
            not_estimable; `recommended` is GET /suggestions?family='s recommendation under the same surface (null
            when the suggestions work on a desirability or the surface cannot be fitted yet). Without the parameter,
            `recommended` is always GET /suggestions' own default recommendation (its `family`: the logit surface of
            a one-response proportion target once it can be fitted, else the Gaussian-process surrogate), whichever
            family the rest of the answer defaults to.
          schema: {type: string, enum: [gaussian, binomial, quasibinomial]}
      responses:
        '200':
          description: The optima.
          content:
            application/json:
              schema:
                if: {required: [family]}
                then: {$ref: '#/components/schemas/BinomialOptimum'}
                else:
                  type: object
                  required: [study_id, version, model_optima, desirability, not_estimable]
                  properties:
                    study_id: {type: integer}
                    version: {type: integer}
                    method: {type: string}
                    region:
                      type: object
                      properties:
                        shape: {type: string, enum: [cube, sphere]}
                        radius: {type: number}
                        constraints:
                          type: array
                          description: The study's constraints as searched, each in the "<=" form.
                          items: {$ref: '#/components/schemas/Constraint'}
                    model_optima:
                      type: array
                      items: {$ref: '#/components/schemas/Prediction'}
                    desirability: {$ref: '#/components/schemas/Desirability'}
                    recommended: {$ref: '#/components/schemas/Recommendation'}
                    starts: {type: integer}
                    failed_starts: {type: integer}
                    not_estimable:
                      type: array
                      items: {type: string}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/suggestions:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    get:
      tags: [model]
      operationId: getSuggestions
      summary: What to run next (core Suggest) - planned, confirm, augment, explore or relocate, each with its prediction and a short explanation. Role read.
      description: >-
        Deterministic for the same study state; never duplicates a pending run; stays inside the study's region and
        constraints (relocations may leave the region up to the engineering limits, never the constraints). With one
        response goal it works on the first response whose goal is maximize or minimize (else the first response).
        With two or more responses whose goal is not none it works on the overall desirability: each trial's D
        (importance-weighted geometric mean of its d, limits defaulting to the observed ranges as in /optimum) is
        maximised, so `response` is "desirability" and predictions are of D. Answered from the model snapshot alone
        (the trials its models were fitted on, so a correction never pairs a new value with an older model), and kept
        per model version, count and family.
      parameters:
        - name: count
          in: query
          schema: {type: integer, minimum: 1, maximum: 100, default: 5}
        - name: family
          in: query
          description: >-
            The model the recommendation, the predictions and the acquisition come from. `gaussian`: the
            Gaussian-process surrogate (the study's polynomial trend plus a Matérn residual; model `surrogate`).
            `binomial` or `quasibinomial`: the response's logit surface of this model version (GET /model?family=)
            as the trend of a Gaussian process on the logit scale (a Matérn residual, fitted by a Laplace
            approximation), model `binomial_glm`: rates and their CIs and PIs computed on the logit scale (inside
            0..100 %), the SD of the expected improvement by the delta method, the kriging believer as one more run of
            the trials' median attempts at the fitted rate. 409 when that surface cannot be fitted yet (too few trials, a trial given as a
            number), 400 when the suggestions work on the desirability of several responses. Default: `quasibinomial`
            when the suggestions work on one response that is a proportion in this model version (declared
            `kind: proportion`, or a `value` whose active trials are all successes out of attempts, at least one; as
            GET /model's default) - falling back to `gaussian` while
            its surface cannot be fitted, with the reason in `family_detail` - else `gaussian`. The logit surface is
            the default for a proportion because it is the model of a rate (binomial variance from the rate, the
            field's extra variation as the quasi-binomial dispersion, intervals inside 0..100 % by construction), and
            in the simulator (tests/sim/field_sim.cc, strategy fieldtune against fieldtune_gaussian, 100 seasons
            per family) its recommendation after 25 trials is as good as the Gaussian surrogate's or better on most
            surface families.
          schema: {type: string, enum: [gaussian, binomial, quasibinomial]}
      responses:
        '200':
          description: The suggestions.
          content:
            application/json:
              schema:
                type: object
                required: [study_id, version, response, suggestions, model, quadratic_adequate]
                properties:
                  study_id: {type: integer}
                  version: {type: integer}
                  response: {type: string, description: 'The response key, or "desirability".'}
                  responses:
                    type: array
                    description: The responses the suggestions serve.
                    items: {type: string}
                  model: {type: string, enum: [none, quadratic, local_gp, surrogate, binomial_glm]}
                  family:
                    type: string
                    enum: [gaussian, binomial, quasibinomial]
                    description: The family that drove these suggestions (see the parameter).
                  family_detail:
                    type: string
                    description: Present when the default binomial family could not be used yet, and why.
                  quadratic_adequate: {type: boolean}
                  adequacy_note: {type: string}
                  recommended: {$ref: '#/components/schemas/Recommendation'}
                  confirmation:
                    type: [object, 'null']
                    properties:
                      m: {type: integer}
                      mean: {type: [number, 'null']}
                      predicted: {type: [number, 'null']}
                      pi: {type: array, items: {type: [number, 'null']}}
                      inside: {type: boolean}
                  confirm_done:
                    type: boolean
                    description: >-
                      The confirmation replicates are done: the trials of runs adopted as "confirm" suggestions at the
                      recommended setting number at least the replicates Suggest asks for (3); `confirmation` says
                      whether their mean agrees with the model. fieldtune tune stops here.
                  suggestions:
                    type: array
                    items: {$ref: '#/components/schemas/Suggestion'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {description: 'conflict - the family asked for cannot be fitted yet (too few trials, a trial given as a number)', $ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/predict:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    post:
      tags: [model]
      operationId: predict
      summary: Predict every estimable response at natural settings (mean, SE, CI, PI for the mean of m runs). Role read.
      requestBody:
        required: true
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              required: [settings]
              properties:
                settings: {$ref: '#/components/schemas/Settings'}
                m: {type: integer, minimum: 1, maximum: 1000, default: 1}
                confidence: {type: number, minimum: 0.5, maximum: 0.999, default: 0.95}
      responses:
        '200':
          description: The predictions.
          content:
            application/json:
              schema:
                type: object
                required: [study_id, version, predictions, not_estimable]
                properties:
                  study_id: {type: integer}
                  version: {type: integer}
                  predictions:
                    type: array
                    items: {$ref: '#/components/schemas/Prediction'}
                  not_estimable:
                    type: array
                    items: {type: string}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/surface:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    get:
      tags: [model]
      operationId: getSurface
      summary: The fitted model's predicted mean on an n x n grid over two factors, the others held at coded values. Role read.
      description: >-
        From the live model snapshot (the ETag is GET /model's for the same response; If-None-Match gives 304),
        computed by core's prediction (each z equals POST /predict's mean at that point). The axes span coded
        [-range, range] in n evenly spaced steps, both ends included, and are given coded and in natural units;
        z[row over y][column over x], as Plotly's contour and surface take them.
      parameters:
        - name: response
          in: query
          description: The response key; required when the study has several responses.
          schema: {type: string}
        - name: x
          in: query
          description: Factor key on the x axis (columns). Default the first factor (the second when y is the first).
          schema: {type: string}
        - name: y
          in: query
          description: Factor key on the y axis (rows), not x. Default the second factor.
          schema: {type: string}
        - name: fixed
          in: query
          description: Coded values of the other factors, KEY:value,... (from -10 to 10); unnamed ones are held at 0.
          schema: {type: string, example: 'lM:0.5'}
        - name: n
          in: query
          schema: {type: integer, minimum: 2, maximum: 101, default: 31}
        - name: range
          in: query
          description: Coded half-width of each axis.
          schema: {type: number, exclusiveMinimum: 0, maximum: 10, default: 1}
      responses:
        '200':
          description: The grid.
          headers:
            ETag: {$ref: '#/components/headers/ModelETag'}
          content:
            application/json:
              schema:
                type: object
                required: [study_id, version, response, x, y, held, z]
                properties:
                  study_id: {type: integer}
                  version: {type: integer}
                  response: {type: string}
                  x: {$ref: '#/components/schemas/SurfaceAxis'}
                  y: {$ref: '#/components/schemas/SurfaceAxis'}
                  held:
                    type: object
                    description: Per held factor key, its coded and natural value.
                    additionalProperties:
                      type: object
                      properties:
                        coded: {type: number}
                        actual: {type: number}
                  z:
                    type: array
                    items: {type: array, items: {type: number}}
        '304':
          description: Not modified (If-None-Match matched the model version).
          headers:
            ETag: {$ref: '#/components/headers/ModelETag'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/events:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    get:
      tags: [model]
      operationId: streamEvents
      summary: Server-sent events - the current model version at once, then one `model` event per new version. Role read.
      responses:
        '200':
          description: 'An event stream: "id: VERSION", "event: model", "data: {study_id, version, active_trials}".'
          content:
            text/event-stream:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/export.csv:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    get:
      tags: [trials]
      operationId: exportCsv
      summary: 'All trials as CSV: trial_id, run_id, std, source, one column per factor and response, excluded, exclusion_reason, outside_region, operator, notes, client_id, version, correction_reason, created_at. Role read.'
      description: >-
        Each trial's current state (corrections applied; version and the last correction_reason say so); source is
        the run's provenance (design, or added by POST /runs), empty for a trial given by settings. The export
        imports back (POST /import) and is read by `fieldtune analyze export.csv` (excluded rows left out, rows
        numbered by trial_id).
      responses:
        '200':
          description: CSV with a header row; a proportion is written successes/attempts.
          content:
            text/csv:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
  /studies/{id}/import:
    parameters:
      - $ref: '#/components/parameters/StudyId'
    post:
      tags: [trials]
      operationId: importCsv
      summary: Import trials from CSV - all rows or none, with a per-row error report. Role field.
      description: |
        Columns: std (standard order of a planned run; optional when factor columns are given), one per factor key,
        one per response key (a number or successes/attempts), optional operator, notes, client_id, and the export's
        trial_id, source, excluded and exclusion_reason (run_id, outside_region, version, correction_reason and
        created_at are accepted and ignored). A row whose trial_id is a trial of this study with the same result, or
        whose client_id is stored with the same result, is replayed (stores nothing): a study's own export imports
        into it as 0 new trials; the same trial_id or client_id with another result refuses the whole import (422
        idempotency-key-reused). An excluded row is stored excluded with its reason. A row of an added run
        (source added) keeps its std only when this study has that added run at the same settings, else it is
        imported by its settings. ?allow_outside=true accepts settings outside the region (flagged).
      parameters:
        - name: allow_outside
          in: query
          schema: {type: boolean}
      requestBody:
        required: true
        content:
          text/csv:
            schema: {type: string}
      responses:
        '201':
          description: What was imported.
          content:
            application/json:
              schema:
                type: object
                required: [study_id, imported, replayed, trial_ids]
                properties:
                  study_id: {type: integer}
                  imported: {type: integer}
                  replayed: {type: integer}
                  trial_ids:
                    type: array
                    items: {type: integer}
                  model_version: {type: integer}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422':
          description: Rows rejected; nothing imported.
          content:
            application/problem+json:
              schema:
                allOf:
                  - $ref: '#/components/schemas/Problem'
                  - type: object
                    properties:
                      errors:
                        type: array
                        items:
                          type: object
                          properties:
                            row: {type: integer, description: 1-based data row (0 for the header)}
                            line: {type: integer}
                            column: {type: string}
                            detail: {type: string}
                            pointer: {type: string, description: 'A problem that is not a row''s (a reused client_id).'}
                            type: {type: string}
        default: {$ref: '#/components/responses/Default'}
  /admin/backup:
    post:
      tags: [system]
      operationId: createBackup
      summary: Back up the database online into the server's backup folder. Role admin.
      description: |
        Copies one consistent snapshot of the database (a read transaction; trials keep being accepted meanwhile)
        into a new file in the folder set by `fieldtune serve --backup-dir` (FIELDTUNE_BACKUP_DIR, default
        `<database folder>/backups`), named by the server `fieldtune-<UTC time>.db`; a client never chooses a path.
        The file is complete (fsynced, then renamed into place) when the response arrives, and is one self-contained
        SQLite file for `fieldtune restore --from FILE --db TARGET`. The backup is recorded in the audit log.
      requestBody:
        required: false
        content:
          application/json:
            schema:
              type: object
              additionalProperties: false
              description: No options; send no body or {}.
      responses:
        '201':
          description: The backup written.
          content:
            application/json:
              schema:
                type: object
                required: [file, bytes, sha256, studies, trials, created_at]
                properties:
                  file: {type: string, description: The file name inside the backup folder.}
                  bytes: {type: integer}
                  sha256: {type: string, pattern: '^[0-9a-f]{64}$'}
                  studies: {type: integer, description: Studies in the backup.}
                  trials: {type: integer, description: Trials (original results) in the backup.}
                  created_at: {type: string, format: date-time, description: Time of the snapshot (UTC).}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '403': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Problem'}
        default: {$ref: '#/components/responses/Default'}
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
  parameters:
    StudyId:
      name: id
      in: path
      required: true
      schema: {type: integer, minimum: 1}
    TrialId:
      name: tid
      in: path
      required: true
      schema: {type: integer, minimum: 1}
    RunId:
      name: rid
      in: path
      required: true
      schema: {type: integer, minimum: 1}
    PageSize:
      name: page_size
      in: query
      description: 'Items per page (AIP-158): at most 1000 are served; absent or 0, all. Not digits: 400.'
      schema: {type: integer, minimum: 0}
    PageToken:
      name: page_token
      in: query
      description: A next_page_token of the same listing with the same filters ("" is the first page); else 400.
      schema: {type: string}
  headers:
    Location:
      description: The path of the created (or, on a replay, the first) resource.
      required: true
      schema: {type: string, pattern: '^/api/v1/'}
    TrialETag:
      description: The trial's version as an entity tag, e.g. "3" (the If-Match of a correction).
      required: true
      schema: {type: string, pattern: '^"[0-9]+"$'}
    ModelETag:
      description: >-
        The model snapshot's entity tag (for If-None-Match); strong, one per version and representation
        ("+diagnostics" and "+gzip" inside the quotes for those).
      required: true
      schema: {type: string, pattern: '^(W/)?"[^"]*"$'}
    IdempotentReplayed:
      description: true when the answer is the replay of an earlier request with the same client_id or Idempotency-Key.
      required: true
      schema: {type: string, enum: ['true']}
    RetryAfter:
      description: Seconds to wait before retrying (429, 503, 507).
      schema: {type: string, pattern: '^[0-9]+$'}
  responses:
    Problem:
      description: >-
        An RFC 9457 problem. 400 - the request is not JSON, not UTF-8, or not of the schema's shape (a wrong type, an
        unknown field, a missing required field, a bad query parameter); 422 - well-formed and of the right shape but
        invalid (a value out of range, settings outside the region, a reused idempotency key with another body);
        409 - conflicts with the stored state; 412 - If-Match failed; 428 - If-Match missing.
      headers:
        Retry-After: {$ref: '#/components/headers/RetryAfter'}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Default:
      description: >-
        Any other problem: 401 (no or bad token), 403 (role too low), 404 (no such resource), 405 (method not allowed
        on the path, with Allow), 408 (the request did not arrive in time), 413 (body over 1 MiB), 429 (too many
        failed tokens, with Retry-After), 500, 503 (storage unavailable or too many connections, with Retry-After),
        507 (disk full, with Retry-After).
      headers:
        Retry-After: {$ref: '#/components/headers/RetryAfter'}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    ClaimConflict:
      description: 'urn:fieldtune:problem:claim-conflict - the run is not the client''s to heartbeat or release.'
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/ClaimConflict'}
    RunRemoveConflict:
      description: 'urn:fieldtune:problem:conflict - the run stays on the sheet; state says why.'
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/RunRemoveConflict'}
  schemas:
    Problem:
      type: object
      required: [type, title, status, detail]
      properties:
        type: {type: string, description: 'urn:fieldtune:problem:<slug>, e.g. unknown-field, outside-region'}
        title: {type: string}
        status: {type: integer, minimum: 400, maximum: 599}
        detail: {type: string}
        pointer: {type: string, description: JSON pointer (RFC 6901) of the offending field}
        trial_id: {type: integer, description: 'idempotency-key-reused: the trial stored with that key.'}
        parameter: {type: string, description: 'invalid-parameter: the query parameter (or header) refused.'}
        errors:
          type: array
          description: >-
            Every problem found in the body (row errors of an import), the first one also as detail and pointer; a
            problem with a pointer always lists itself here.
          items:
            type: object
            properties:
              pointer: {type: string}
              detail: {type: string}
              type: {type: string, description: 'The item''s own problem type, e.g. urn:fieldtune:problem:wrong-type.'}
              row: {type: integer, description: 1-based data row (0 for the header)}
              line: {type: integer}
              column: {type: string}
    Role:
      type: string
      enum: [admin, field, read]
    NextPageToken:
      type: string
      description: Pass as ?page_token= for the next page; "" on the last page.
    Token:
      type: object
      required: [id, name, role, created_at]
      properties:
        id: {type: integer}
        name: {type: string}
        role: {$ref: '#/components/schemas/Role'}
        created_at: {type: string, format: date-time}
    Settings:
      type: object
      description: Natural value per factor key.
      additionalProperties: {type: number}
    Factor:
      type: object
      additionalProperties: false
      required: [key, low, high]
      properties:
        key: {type: string, pattern: '^[A-Za-z_][A-Za-z0-9_]{0,63}$'}
        label: {type: string, maxLength: 200}
        unit: {type: string, maxLength: 50}
        low: {type: number}
        high: {type: number, description: Must be greater than low.}
        engineering_low:
          type: [number, 'null']
          description: Engineering limit below the design's low (natural units); suggestions may relocate down to it. At most the lowest planned setting.
        engineering_high:
          type: [number, 'null']
          description: Engineering limit above the design's high; at least the highest planned setting.
        step:
          type: [number, 'null']
          exclusiveMinimum: 0
          description: >-
            The factor's resolution, the finest setting the machine takes (e.g. 0.01 rad/s); at most high - low, with
            low and high its multiples. Generated design runs (stored and previewed) and every suggestion but a planned
            run are its multiples, written as that decimal (3.24, not 3.2358): the nearest inside the region, else the
            one towards the design centre. The dashboard shows settings with its decimals. Null or absent, none.
        letter: {type: string, readOnly: true}
    Constraint:
      type: object
      additionalProperties: false
      required: [terms, op, rhs]
      description: >-
        A linear constraint over the factors in natural units, sum of terms[key] * x[key] op rhs, e.g.
        {terms: {omega: 1, theta: -0.01}, op: "<=", rhs: 1.9}. It must hold at the design centre and at every planned
        run; the optimum and the suggestions stay inside it.
      properties:
        terms:
          type: object
          minProperties: 1
          description: Coefficient per factor key (absent keys are 0; not all zero).
          additionalProperties: {type: number}
        op: {type: string, enum: ['<=', '>=']}
        rhs: {type: number}
    Region:
      type: string
      enum: [cube, sphere]
      default: cube
      description: Where the optimiser and the suggestions search - the coded cube, or the sphere through the farthest planned run (a CCD's alpha) - intersected with the constraints.
    ResponseDef:
      type: object
      additionalProperties: false
      required: [key]
      properties:
        key: {type: string, pattern: '^[A-Za-z_][A-Za-z0-9_]{0,63}$'}
        label: {type: string}
        unit: {type: string}
        goal: {type: string, enum: [maximize, minimize, target, in_range, none], default: none}
        lower: {type: [number, 'null']}
        upper: {type: [number, 'null']}
        target: {type: [number, 'null']}
        weight: {type: number, minimum: 0.1, maximum: 10, default: 1}
        importance: {type: integer, minimum: 1, maximum: 5, default: 3}
        min_value: {type: [number, 'null'], description: Physical lower bound (e.g. 0 for a success rate)}
        max_value: {type: [number, 'null'], description: Physical upper bound (e.g. 100 for a percentage)}
        kind:
          type: string
          enum: [value, proportion]
          default: value
          description: >-
            `value`: a measured number. `proportion`: a success rate recorded as successes out of attempts - every
            trial must give `{successes, attempts}` (a plain number is 422 invalid-value, 0 attempts 422 out-of-range),
            min_value and max_value default to 0 and 100, and GET /model?family=quasibinomial (or binomial) fits its
            logit surface. A `value` response whose active trials all come as counts (at least one) is a proportion by
            implication: the binomial families work on it too, and they are its default (GET /model, /optimum and
            /suggestions without `family`) until a trial arrives as a plain number.
    Design:
      type: object
      additionalProperties: false
      required: [type]
      properties:
        type:
          type: string
          enum: [box_behnken, central_composite, factorial_2level, factorial_3level, maximin_latin_hypercube, custom]
          description: >-
            `maximin_latin_hypercube`: `points` runs (2 to 50), each factor at `points` equally spaced levels from
            low to high used once, spread as far apart as possible and kept off the centre runs; a start for a study
            whose next runs come from GET /suggestions, as it leaves no part of the region far from a run (pick
            points above the model's term count, e.g. 12 and one centre point for a quadratic in 3 factors).
        points: {type: integer, minimum: 0, description: maximin_latin_hypercube only - the number of Latin runs}
        centre_points: {type: integer, minimum: 0}
        axial_centre_points: {type: integer, minimum: 0}
        replicates: {type: integer, minimum: 1}
        blocks: {type: integer, minimum: 1}
        randomize: {type: boolean}
        seed: {type: integer, minimum: 0}
        alpha: {type: string, enum: [rotatable, orthogonal, spherical, face_centred, custom]}
        alpha_value: {type: number}
        inscribed: {type: boolean}
        fraction: {type: string, enum: [full, half]}
        runs:
          type: array
          description: custom designs only - natural settings of each run
          items: {$ref: '#/components/schemas/Settings'}
    NewStudy:
      type: object
      additionalProperties: false
      required: [name, factors, responses, design]
      properties:
        name: {type: string, minLength: 1, maxLength: 200}
        notes: {type: string}
        model: {type: string, enum: [mean, linear, 2fi, quadratic, cubic], default: quadratic}
        factors:
          type: array
          minItems: 1
          maxItems: 12
          items: {$ref: '#/components/schemas/Factor'}
        responses:
          type: array
          minItems: 1
          maxItems: 20
          items: {$ref: '#/components/schemas/ResponseDef'}
        design: {$ref: '#/components/schemas/Design'}
        region: {$ref: '#/components/schemas/Region'}
        constraints:
          type: array
          maxItems: 20
          items: {$ref: '#/components/schemas/Constraint'}
    Study:
      type: object
      required: [id, name, notes, archived, model, factors, responses, design, created_at, updated_at]
      properties:
        id: {type: integer}
        name: {type: string}
        notes: {type: string}
        archived: {type: boolean}
        model: {type: string}
        factors:
          type: array
          items: {$ref: '#/components/schemas/Factor'}
        responses:
          type: array
          items: {$ref: '#/components/schemas/ResponseDef'}
        design: {$ref: '#/components/schemas/Design'}
        region: {$ref: '#/components/schemas/Region'}
        constraints:
          type: array
          items: {$ref: '#/components/schemas/Constraint'}
        created_at: {type: string, format: date-time}
        updated_at: {type: string, format: date-time}
    Run:
      type: object
      required: [id, std_order, run_order, block, settings, coded, source, reason]
      properties:
        id: {type: integer}
        std_order: {type: integer}
        run_order: {type: integer}
        block: {type: integer}
        settings: {$ref: '#/components/schemas/Settings'}
        coded: {$ref: '#/components/schemas/Settings'}
        source:
          type: string
          enum: [design, added]
          description: design - one of the design's planned runs; added - appended later by POST /studies/{id}/runs.
        reason:
          type: string
          enum: ['', manual, explore, confirm, augment, relocate]
          description: Why an added run was added (manual, or the adopted suggestion's reason); empty for design runs.
        status: {type: string, enum: [pending, done, excluded]}
        trial_ids:
          type: array
          items: {type: integer}
        claimed_by:
          type: [string, 'null']
          description: >-
            The work-queue client holding the run (POST /studies/{id}/runs:claim), or null when nobody does (never
            claimed, released, completed by a trial, or its lease expired). Listed with status.
        lease_expires_at:
          type: [string, 'null']
          description: UTC end of the holder's lease, YYYY-MM-DDTHH:MM:SS.mmmZ; null when nobody holds the run.
    RemovedRun:
      type: object
      additionalProperties: false
      required: [study_id, removed]
      properties:
        study_id: {type: integer}
        removed: {$ref: '#/components/schemas/Run'}
    LeaseRequest:
      type: object
      additionalProperties: false
      required: [client]
      properties:
        client: {type: string, minLength: 1, maxLength: 200, description: 'Who claims: a crew, a rig, a controller.'}
        lease_seconds: {type: number, minimum: 0.5, maximum: 86400, default: 60}
    ClaimedRun:
      allOf:
        - {$ref: '#/components/schemas/Run'}
        - type: object
          required: [study_id, status, trial_ids, claimed_by, lease_expires_at]
          properties:
            study_id: {type: integer}
            own: {type: boolean, description: 'Claims only: the client held this run already (200).'}
            added: {type: boolean, description: 'Claims only: a suggestion was adopted as this run (its reason says which rule).'}
    ClaimConflict:
      allOf:
        - {$ref: '#/components/schemas/Problem'}
        - type: object
          required: [run_id, state, claimed_by]
          properties:
            run_id: {type: integer}
            state:
              type: string
              enum: [claimed_by_other, not_claimed, done]
              description: >-
                claimed_by_other - another client holds an unexpired lease; not_claimed - nobody holds it (released,
                or the lease expired: claim again); done - it has a trial.
            claimed_by: {type: [string, 'null']}
    RunRemoveConflict:
      allOf:
        - {$ref: '#/components/schemas/Problem'}
        - type: object
          properties:
            run_id: {type: integer}
            state:
              type: string
              enum: [design_run, has_trial, claimed, archived]
              description: >-
                design_run - one of the design's runs; has_trial - a trial names it (exclude the trial instead);
                claimed - a client holds an unexpired lease on it; archived - the study is archived.
    RunRequest:
      type: object
      additionalProperties: false
      required: [settings]
      properties:
        settings: {$ref: '#/components/schemas/Settings'}
        reason: {type: string, enum: [manual, explore, confirm, augment, relocate], default: manual}
        client_id: {type: string, maxLength: 200}
        allow_outside: {type: boolean, default: false}
    AddedRun:
      allOf:
        - {$ref: '#/components/schemas/Run'}
        - type: object
          required: [study_id, outside_region, client_id]
          properties:
            study_id: {type: integer}
            outside_region: {type: boolean}
            client_id: {type: [string, 'null']}
    ResponseValue:
      description: A number, or successes out of attempts (value = 100 * successes / attempts).
      oneOf:
        - type: number
        - type: object
          additionalProperties: false
          required: [successes, attempts]
          properties:
            successes: {type: integer, minimum: 0}
            attempts: {type: integer, minimum: 1}
            value: {type: number, description: 100 * successes / attempts (as a trial returns it; checked when sent).}
    TrialRequest:
      type: object
      additionalProperties: false
      required: [responses]
      description: Exactly one of run_id or settings.
      properties:
        run_id: {type: integer, minimum: 1}
        settings: {$ref: '#/components/schemas/Settings'}
        responses:
          type: object
          minProperties: 1
          additionalProperties: {$ref: '#/components/schemas/ResponseValue'}
        operator: {type: string, maxLength: 200}
        notes: {type: string}
        client_id: {type: string, maxLength: 200}
        client:
          type: string
          maxLength: 200
          description: >-
            The work-queue client submitting (fieldtune tune sends its --client). A trial for a run another client
            holds an unexpired lease on is then refused (409 conflict), so a run taken over after an expired lease
            is not done twice. A trial for a held run completes the claim either way.
        allow_outside: {type: boolean, default: false}
    TrialCorrection:
      type: object
      additionalProperties: false
      required: [responses, reason]
      description: A TrialRequest and the reason for the correction. Exactly one of run_id or settings.
      properties:
        run_id: {type: integer, minimum: 1}
        settings: {$ref: '#/components/schemas/Settings'}
        responses:
          type: object
          minProperties: 1
          additionalProperties: {$ref: '#/components/schemas/ResponseValue'}
        operator: {type: string, maxLength: 200}
        notes: {type: string}
        client_id: {type: string, maxLength: 200}
        allow_outside: {type: boolean, default: false}
        reason: {type: string, minLength: 1, maxLength: 2000}
    Reason:
      type: object
      additionalProperties: false
      required: [reason]
      properties:
        reason: {type: string, minLength: 1, maxLength: 2000}
    Trial:
      type: object
      required: [id, study_id, version, cursor, settings, responses, excluded, created_at]
      properties:
        id: {type: integer}
        study_id: {type: integer}
        version: {type: integer, description: '1 + the number of corrections, exclusions and inclusions'}
        cursor: {type: integer}
        run_id: {type: [integer, 'null']}
        settings: {$ref: '#/components/schemas/Settings'}
        responses:
          type: object
          description: Per response key, the number, or successes out of attempts with their value (accepted back as given).
          additionalProperties: {$ref: '#/components/schemas/ResponseValue'}
        outside_region: {type: boolean}
        operator: {type: string}
        notes: {type: string}
        client_id: {type: [string, 'null']}
        excluded: {type: boolean}
        exclusion_reason: {type: string}
        correction_reason: {type: string}
        created_by: {type: string}
        created_at: {type: string, format: date-time}
        updated_at: {type: string, format: date-time}
        model_version: {type: integer, description: The model version after this write (write responses only)}
    Model:
      description: |
        The live analysis of one response: when estimable, the analysis object of `fieldtune analyze --format json`
        plus estimable, study_id and version, with diagnostics null unless asked for with `include=diagnostics`;
        otherwise response, n and a detail saying what is missing.
        Numbers that are not finite (an F with no residual degrees of freedom, say) are null.
      type: object
      required: [estimable]
      if:
        properties:
          estimable: {const: true}
      then: {$ref: '#/components/schemas/EstimableModel'}
      else: {$ref: '#/components/schemas/NotEstimableModel'}
    ModelVersion:
      type: integer
      description: |
        The id of the latest trial row of the study when this model was built (0: none; the trials listing's
        cursor). The model is a consistent snapshot: n counts the active trials with that response up to it.
    NotEstimableModel:
      type: object
      additionalProperties: false
      required: [response, estimable, study_id, version, n, detail]
      properties:
        response: {type: string}
        estimable: {const: false}
        study_id: {type: integer}
        version: {$ref: '#/components/schemas/ModelVersion'}
        n: {type: integer, minimum: 0}
        detail: {type: string}
    EstimableModel:
      type: object
      additionalProperties: false
      required: [response, estimable, study_id, version, model, n, factors, terms, coefficients, anova, fit, equation,
                 contribution, canonical, diagnostics, fit_summary, aliased, removed, warnings]
      properties:
        response: {type: string}
        estimable: {const: true}
        study_id: {type: integer}
        version: {$ref: '#/components/schemas/ModelVersion'}
        model: {type: string, enum: [mean, linear, 2fi, quadratic, cubic]}
        n: {type: integer, minimum: 1}
        factors:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [letter, key, label, unit, low, high]
            properties:
              letter: {type: string}
              key: {type: string}
              label: {type: string}
              unit: {type: string}
              low: {type: number}
              high: {type: number}
        terms: {type: array, items: {type: string}, description: 'The fitted terms in coded letters, e.g. Intercept, A, AB, A^2.'}
        coefficients:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [term, estimate, std_error, t, p, ci_low, ci_high, vif]
            properties:
              term: {type: string}
              estimate: {$ref: '#/components/schemas/NumberOrNull'}
              std_error: {$ref: '#/components/schemas/NumberOrNull'}
              t: {$ref: '#/components/schemas/NumberOrNull'}
              p: {$ref: '#/components/schemas/NumberOrNull'}
              ci_low: {$ref: '#/components/schemas/NumberOrNull'}
              ci_high: {$ref: '#/components/schemas/NumberOrNull'}
              vif: {$ref: '#/components/schemas/NumberOrNull'}
        anova:
          type: array
          description: 'Rows model, each term, residual, lack_of_fit, pure_error (when replicated) and total.'
          items:
            type: object
            additionalProperties: false
            required: [source, ss, df, ms, f, p]
            properties:
              source: {type: string}
              ss: {$ref: '#/components/schemas/NumberOrNull'}
              df: {type: integer}
              ms: {$ref: '#/components/schemas/NumberOrNull'}
              f: {$ref: '#/components/schemas/NumberOrNull'}
              p: {$ref: '#/components/schemas/NumberOrNull'}
        fit:
          type: object
          additionalProperties: false
          required: [std_dev, mean, cv_pct, r2, adj_r2, pred_r2, press, adeq_precision]
          properties:
            std_dev: {$ref: '#/components/schemas/NumberOrNull'}
            mean: {$ref: '#/components/schemas/NumberOrNull'}
            cv_pct: {$ref: '#/components/schemas/NumberOrNull'}
            r2: {$ref: '#/components/schemas/NumberOrNull'}
            adj_r2: {$ref: '#/components/schemas/NumberOrNull'}
            pred_r2: {$ref: '#/components/schemas/NumberOrNull'}
            press: {$ref: '#/components/schemas/NumberOrNull'}
            adeq_precision: {$ref: '#/components/schemas/NumberOrNull'}
        equation:
          type: object
          additionalProperties: false
          required: [coded, actual]
          properties:
            coded: {type: string}
            actual: {type: string}
        contribution:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [factor, k, rank]
            properties:
              factor: {type: string}
              k: {$ref: '#/components/schemas/NumberOrNull'}
              rank: {type: integer}
        canonical:
          description: The stationary point and eigen-analysis of a quadratic model; null for other models.
          oneOf:
            - type: 'null'
            - type: object
              additionalProperties: false
              required: [stationary_point, predicted, eigenvalues, eigenvectors, nature, inside_region]
              properties:
                stationary_point:
                  type: object
                  additionalProperties: false
                  required: [coded, actual]
                  properties:
                    coded: {type: array, items: {$ref: '#/components/schemas/NumberOrNull'}}
                    actual: {type: array, items: {$ref: '#/components/schemas/NumberOrNull'}}
                predicted: {$ref: '#/components/schemas/NumberOrNull'}
                eigenvalues: {type: array, items: {$ref: '#/components/schemas/NumberOrNull'}}
                eigenvectors: {type: array, items: {type: array, items: {$ref: '#/components/schemas/NumberOrNull'}}}
                nature: {type: string}
                inside_region: {type: boolean}
        diagnostics:
          type: [array, 'null']
          description: Per-run diagnostics in trial order; null unless the request has include=diagnostics.
          items:
            type: object
            additionalProperties: false
            required: [run, actual, predicted, residual, leverage, student_internal, student_external, cooks_distance,
                       dffits]
            properties:
              run: {type: integer, description: The trial id.}
              actual: {$ref: '#/components/schemas/NumberOrNull'}
              predicted: {$ref: '#/components/schemas/NumberOrNull'}
              residual: {$ref: '#/components/schemas/NumberOrNull'}
              leverage: {$ref: '#/components/schemas/NumberOrNull'}
              student_internal: {$ref: '#/components/schemas/NumberOrNull'}
              student_external: {$ref: '#/components/schemas/NumberOrNull'}
              cooks_distance: {$ref: '#/components/schemas/NumberOrNull'}
              dffits: {$ref: '#/components/schemas/NumberOrNull'}
        fit_summary:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [model, seq_ss, seq_df, seq_f, seq_p, lof_ss, lof_df, lof_f, lof_p, r2, adj_r2, pred_r2, press,
                       aliased, suggested]
            properties:
              model: {type: string}
              seq_ss: {$ref: '#/components/schemas/NumberOrNull'}
              seq_df: {type: integer}
              seq_f: {$ref: '#/components/schemas/NumberOrNull'}
              seq_p: {$ref: '#/components/schemas/NumberOrNull'}
              lof_ss: {$ref: '#/components/schemas/NumberOrNull'}
              lof_df: {type: integer}
              lof_f: {$ref: '#/components/schemas/NumberOrNull'}
              lof_p: {$ref: '#/components/schemas/NumberOrNull'}
              r2: {$ref: '#/components/schemas/NumberOrNull'}
              adj_r2: {$ref: '#/components/schemas/NumberOrNull'}
              pred_r2: {$ref: '#/components/schemas/NumberOrNull'}
              press: {$ref: '#/components/schemas/NumberOrNull'}
              aliased: {type: boolean}
              suggested: {type: boolean}
        aliased: {type: array, items: {type: string}}
        removed: {type: array, items: {type: string}}
        warnings: {type: array, items: {type: string}}
    BinomialModel:
      description: |
        The binomial (logit) surface of one proportion response (GET /model?family=binomial|quasibinomial): when
        estimable, the `binomial` object of `fieldtune analyze --family ... --format json` plus estimable, study_id and
        version; otherwise response, family, n and a detail. Rates are percentages; logit-scale estimates are in coded
        units. Numbers that are not finite are null.
      type: object
      required: [estimable, family]
      if:
        properties:
          estimable: {const: true}
      then: {$ref: '#/components/schemas/EstimableBinomialModel'}
      else: {$ref: '#/components/schemas/NotEstimableBinomialModel'}
    NotEstimableBinomialModel:
      type: object
      additionalProperties: false
      required: [response, family, estimable, study_id, version, n, detail]
      properties:
        response: {type: string}
        family: {type: string, enum: [binomial, quasibinomial]}
        estimable: {const: false}
        study_id: {type: integer}
        version: {$ref: '#/components/schemas/ModelVersion'}
        n: {type: integer, minimum: 0}
        detail: {type: string}
    RateInterval:
      type: object
      description: A predicted rate (percent) with its CI from the logit scale (eta -+ q se_eta, transformed).
      required: [rate, ci_low, ci_high, eta, se_eta]
      properties:
        rate: {$ref: '#/components/schemas/NumberOrNull'}
        ci_low: {$ref: '#/components/schemas/NumberOrNull'}
        ci_high: {$ref: '#/components/schemas/NumberOrNull'}
        eta: {$ref: '#/components/schemas/NumberOrNull'}
        se_eta: {$ref: '#/components/schemas/NumberOrNull'}
    EstimableBinomialModel:
      type: object
      additionalProperties: false
      required: [response, family, link, model, n, attempts, successes, terms, aliased, coefficients, deviance_table,
                 lack_of_fit, fit, contribution, optimum, separation, runs, warnings, read_me, estimable, study_id,
                 version]
      properties:
        response: {type: string}
        family: {type: string, enum: [binomial, quasibinomial]}
        link: {const: logit}
        model: {type: string}
        n: {type: integer, minimum: 1}
        attempts: {$ref: '#/components/schemas/NumberOrNull'}
        successes: {$ref: '#/components/schemas/NumberOrNull'}
        terms: {type: array, items: {type: string}}
        aliased: {type: array, items: {type: string}}
        coefficients:
          type: array
          description: Logit-scale estimates in coded units; statistic is Wald z (binomial) or t (quasibinomial), as R's summary.glm.
          items:
            type: object
            additionalProperties: false
            required: [term, estimate, std_error, statistic, p, ci_low, ci_high]
            properties:
              term: {type: string}
              estimate: {$ref: '#/components/schemas/NumberOrNull'}
              std_error: {$ref: '#/components/schemas/NumberOrNull'}
              statistic: {$ref: '#/components/schemas/NumberOrNull'}
              p: {$ref: '#/components/schemas/NumberOrNull'}
              ci_low: {$ref: '#/components/schemas/NumberOrNull'}
              ci_high: {$ref: '#/components/schemas/NumberOrNull'}
        deviance_table:
          type: array
          description: >-
            Type III analysis of deviance, one row per term (the model refitted without it): the deviance increase,
            lr_chisq = deviance / dispersion with its chi-squared p (R drop1(test = "Chisq")), f = (deviance / df) /
            dispersion with its F p (quasibinomial; null for binomial), and p, the family's test.
          items:
            type: object
            additionalProperties: false
            required: [term, df, deviance, lr_chisq, chisq_p, f, f_p, p]
            properties:
              term: {type: string}
              df: {type: integer}
              deviance: {$ref: '#/components/schemas/NumberOrNull'}
              lr_chisq: {$ref: '#/components/schemas/NumberOrNull'}
              chisq_p: {$ref: '#/components/schemas/NumberOrNull'}
              f: {$ref: '#/components/schemas/NumberOrNull'}
              f_p: {$ref: '#/components/schemas/NumberOrNull'}
              p: {$ref: '#/components/schemas/NumberOrNull'}
        lack_of_fit:
          description: Deviance lack of fit against the settings' own rates; null without replicated settings.
          oneOf:
            - type: 'null'
            - type: object
              additionalProperties: false
              required: [settings, lof_deviance, lof_df, pe_deviance, pe_df, pe_dispersion, chisq_p, f, f_p, p]
              properties:
                settings: {type: integer}
                lof_deviance: {$ref: '#/components/schemas/NumberOrNull'}
                lof_df: {type: integer}
                pe_deviance: {$ref: '#/components/schemas/NumberOrNull'}
                pe_df: {type: integer}
                pe_dispersion: {$ref: '#/components/schemas/NumberOrNull'}
                chisq_p: {$ref: '#/components/schemas/NumberOrNull'}
                f: {$ref: '#/components/schemas/NumberOrNull'}
                f_p: {$ref: '#/components/schemas/NumberOrNull'}
                p: {$ref: '#/components/schemas/NumberOrNull'}
        fit:
          type: object
          additionalProperties: false
          required: [deviance, df_residual, null_deviance, df_null, deviance_p, pearson_chisq, dispersion,
                     pearson_dispersion, deviance_r2, mcfadden_r2, log_likelihood, aic, iterations, converged]
          properties:
            deviance: {$ref: '#/components/schemas/NumberOrNull'}
            df_residual: {type: integer}
            null_deviance: {$ref: '#/components/schemas/NumberOrNull'}
            df_null: {type: integer}
            deviance_p: {$ref: '#/components/schemas/NumberOrNull'}
            pearson_chisq: {$ref: '#/components/schemas/NumberOrNull'}
            dispersion: {$ref: '#/components/schemas/NumberOrNull'}
            pearson_dispersion: {$ref: '#/components/schemas/NumberOrNull'}
            deviance_r2: {$ref: '#/components/schemas/NumberOrNull'}
            mcfadden_r2: {$ref: '#/components/schemas/NumberOrNull'}
            log_likelihood: {$ref: '#/components/schemas/NumberOrNull'}
            aic: {$ref: '#/components/schemas/NumberOrNull'}
            iterations: {type: integer}
            converged: {type: boolean}
        contribution:
          type: array
          description: Contribution rate per factor with the LR statistics in place of F.
          items:
            type: object
            additionalProperties: false
            required: [factor, k, rank]
            properties:
              factor: {type: string}
              k: {$ref: '#/components/schemas/NumberOrNull'}
              rank: {type: integer}
        optimum:
          description: The rate's optimum over the study's region (its maximum, the minimum for goal minimize) at 95 %.
          oneOf:
            - type: 'null'
            - allOf:
                - $ref: '#/components/schemas/RateInterval'
                - type: object
                  required: [coded, actual, on_boundary, outside_design_hull, unvisited_corner]
                  properties:
                    coded: {type: array, items: {$ref: '#/components/schemas/NumberOrNull'}}
                    actual: {type: array, items: {$ref: '#/components/schemas/NumberOrNull'}}
                    on_boundary: {type: boolean}
                    outside_design_hull: {type: boolean}
                    unvisited_corner: {type: boolean}
        separation:
          type: object
          additionalProperties: false
          required: [detected, runs, terms]
          properties:
            detected: {type: boolean, description: 'Runs with no or all successes fitted at 0 or 100 % (the estimate diverges) - read the warning.'}
            runs: {type: array, items: {type: integer}, description: Trial ids of the boundary runs.}
            terms: {type: array, items: {type: string}, description: Terms whose estimates were still diverging.}
        runs:
          type: array
          items:
            type: object
            additionalProperties: false
            required: [run, observed, fitted, pearson_residual, deviance_residual]
            properties:
              run: {type: integer, description: The trial id.}
              observed: {$ref: '#/components/schemas/NumberOrNull'}
              fitted: {$ref: '#/components/schemas/NumberOrNull'}
              pearson_residual: {$ref: '#/components/schemas/NumberOrNull'}
              deviance_residual: {$ref: '#/components/schemas/NumberOrNull'}
        warnings: {type: array, items: {type: string}}
        read_me: {type: string, description: 'One sentence on which analysis to read: this surface or the least-squares table.'}
        estimable: {const: true}
        study_id: {type: integer}
        version: {$ref: '#/components/schemas/ModelVersion'}
    BinomialOptimum:
      type: object
      additionalProperties: false
      required: [study_id, version, family, region, method, model_optima, not_estimable]
      properties:
        study_id: {type: integer}
        version: {type: integer}
        family: {type: string, enum: [binomial, quasibinomial]}
        method: {type: string}
        region:
          type: object
          properties:
            shape: {type: string, enum: [cube, sphere]}
            radius: {type: number}
            constraints:
              type: array
              items: {$ref: '#/components/schemas/Constraint'}
        model_optima:
          type: array
          items:
            allOf:
              - $ref: '#/components/schemas/RateInterval'
              - type: object
                required: [response, goal, settings, confidence, separation, flags]
                properties:
                  response: {type: string}
                  goal: {type: string, enum: [maximize, minimize]}
                  settings: {$ref: '#/components/schemas/CodedActualSettings'}
                  confidence: {type: number}
                  separation: {type: boolean, description: 'The fit shows separation (see GET /model with family).'}
                  flags: {$ref: '#/components/schemas/SolutionFlags'}
        not_estimable:
          type: array
          items: {type: string}
        recommended: {$ref: '#/components/schemas/Recommendation'}
    NumberOrNull:
      type: [number, 'null']
      description: A number; null where it is not finite (or not defined).
    SurfaceAxis:
      type: object
      required: [key, coded, actual]
      properties:
        key: {type: string}
        coded: {type: array, items: {type: number}}
        actual: {type: array, items: {type: number}}
    Prediction:
      type: object
      required: [response, settings, predicted, se, ci, pi, flags]
      properties:
        response: {type: string}
        goal: {type: string}
        settings:
          type: object
          properties:
            coded: {$ref: '#/components/schemas/Settings'}
            actual: {$ref: '#/components/schemas/Settings'}
        predicted: {type: [number, 'null']}
        se: {type: [number, 'null']}
        ci: {type: array, items: {type: [number, 'null']}}
        pi: {type: array, items: {type: [number, 'null']}}
        clipped: {type: boolean, description: An interval end was clipped to the response's physical bounds.}
        m: {type: integer}
        leverage: {type: [number, 'null']}
        desirability: {type: [number, 'null']}
        flags: {$ref: '#/components/schemas/SolutionFlags'}
    ResponsePrediction:
      type: object
      required: [response, predicted, se, ci, pi, m, leverage]
      description: One response's prediction at a desirability solution.
      properties:
        response: {type: string}
        predicted: {type: [number, 'null']}
        se: {type: [number, 'null']}
        ci: {type: array, items: {type: [number, 'null']}}
        pi: {type: array, items: {type: [number, 'null']}}
        clipped: {type: boolean, description: An interval end was clipped to the response's physical bounds.}
        m: {type: integer}
        leverage: {type: [number, 'null']}
        desirability: {type: [number, 'null']}
    Recommendation:
      description: >-
        The surrogate's best setting on the study's suggestion target (the same object in GET /optimum and GET
        /suggestions); null when the study has no response or no surrogate can be fitted yet.
      oneOf:
        - type: 'null'
        - type: object
          required: [response, settings, predicted, se, ci, pi, m, leverage, flags, rule, trend, explanation]
          properties:
            response: {type: string, description: 'The response key recommended for, or desirability (several responses with goals).'}
            settings: {$ref: '#/components/schemas/CodedActualSettings'}
            predicted: {type: [number, 'null']}
            se: {type: [number, 'null']}
            ci: {type: array, items: {type: [number, 'null']}}
            pi: {type: array, items: {type: [number, 'null']}}
            m: {type: integer}
            leverage: {type: [number, 'null']}
            flags: {$ref: '#/components/schemas/SolutionFlags'}
            rule: {type: string, description: 'How the setting was chosen: posterior_mean (the Gaussian surrogate''s posterior mean), or rate_posterior_mean on a logit surface (the expected success rate, E[logistic(eta)] under the latent posterior).'}
            trend: {type: string, description: 'The surrogate''s trend, e.g. quadratic.'}
            explanation: {type: string}
    CodedActualSettings:
      type: object
      properties:
        coded: {$ref: '#/components/schemas/Settings'}
        actual: {$ref: '#/components/schemas/Settings'}
    SolutionFlags:
      type: object
      properties:
        on_boundary: {type: boolean}
        outside_design_hull: {type: boolean}
        unvisited_corner: {type: boolean}
        desirability_capped: {type: boolean}
        extrapolated: {type: boolean, description: 'Leverage above the largest of the design points (predict, recommendation).'}
    Desirability:
      type: object
      required: [solutions, capped]
      properties:
        solutions:
          type: array
          items:
            type: object
            properties:
              settings: {$ref: '#/components/schemas/CodedActualSettings'}
              desirability: {type: [number, 'null']}
              leverage: {type: [number, 'null']}
              responses:
                type: array
                description: Each response's prediction at the solution's settings (the settings and flags are the solution's).
                items: {$ref: '#/components/schemas/ResponsePrediction'}
              flags: {$ref: '#/components/schemas/SolutionFlags'}
        capped: {type: boolean}
        capped_responses: {type: array, items: {type: string}}
        goals:
          type: array
          items:
            type: object
            properties:
              response: {type: string}
              goal: {type: string, enum: [none, maximize, minimize, target, in_range]}
              lower: {type: [number, 'null']}
              upper: {type: [number, 'null']}
              target: {type: [number, 'null']}
              weight: {type: [number, 'null']}
              weight_upper: {type: [number, 'null']}
              importance: {type: integer}
    Suggestion:
      type: object
      required: [reason, settings, predicted, se, ci, pi, explanation]
      properties:
        reason: {type: string, enum: [planned, confirm, augment, explore, relocate]}
        run_id: {type: integer}
        run_order: {type: integer}
        settings: {$ref: '#/components/schemas/CodedActualSettings'}
        predicted: {type: [number, 'null']}
        se: {type: [number, 'null']}
        ci: {type: array, items: {type: [number, 'null']}}
        pi: {type: array, items: {type: [number, 'null']}}
        expected_improvement:
          type: [number, 'null']
          description: >-
            For explore (and a confirm chosen by it): the knowledge gradient under the surrogate, in response units: how
            much one run at this setting is expected to raise the best posterior mean over the region (the
            recommendation's value), E[max after the run] - max now. Not the classic expected improvement over the best
            observed value. 0 for the other reasons (planned, augment, relocate, and a confirm once no setting promises
            a gain).
        explanation: {type: string}
