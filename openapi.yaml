openapi: 3.1.0
info:
  title: ftc-api
  description: Runs the closed-loop scenarios of Zhou & Xu (2015), robust fault-tolerant control of a non-affine UAV, and returns trajectories and metrics. Angles are in radians, all quantities SI.
  license:
    name: MIT OR Apache-2.0
    identifier: MIT OR Apache-2.0
  version: 0.1.0
paths:
  /v1/benchmarks:
    get:
      tags:
      - benchmarks
      summary: The stored benchmark runs, oldest first, one page at a time.
      operationId: listBenchmarks
      parameters:
      - name: offset
        in: query
        description: Items to skip (default 0).
        required: false
        schema:
          type: integer
          minimum: 0
      - name: limit
        in: query
        description: Items to answer at most (default 100, at most 1000).
        required: false
        schema:
          type: integer
          maximum: 1000
          minimum: 1
      responses:
        '200':
          description: One page of the stored runs
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/BenchmarkList'
        '422':
          description: '`offset` or `limit` is malformed or out of range'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    post:
      tags:
      - benchmarks
      summary: |-
        Stores a run of the benchmark suite and queues it; runs fly one at a time on the
        service's workers. `GET /v1/benchmarks/{id}` follows its progress (flights flown) and
        holds its report once completed: the `report.json` of `ftc benchmark` with the same
        designs, cases and `reduced`.
      description: |-
        An unknown design or case, or one given twice, answers 422 `invalid-benchmark` naming
        the field; the stored runs are limited like the campaigns (422 `limit`).
      operationId: createBenchmark
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/BenchmarkRequest'
        required: true
      responses:
        '202':
          description: Stored and queued
          headers:
            Location:
              schema:
                type: string
              description: 'The run: `/v1/benchmarks/{id}`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/BenchmarkSummary'
        '400':
          description: The body is not JSON; `field` is where the parser stopped
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: 'The service has an API token and the request did not send it as `Authorization: Bearer TOKEN`'
          headers:
            WWW-Authenticate:
              schema:
                type: string
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: The body exceeds the size limit
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: The body is not sent as `application/json`
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: The request is invalid (`invalid-benchmark`, `field` names it) or the store is full (`limit`)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/benchmarks/{id}:
    get:
      tags:
      - benchmarks
      summary: 'A run: its request, status, progress (flights flown) and, once completed, its report.'
      operationId: getBenchmark
      parameters:
      - name: id
        in: path
        description: Benchmark run id
        required: true
        schema:
          type: string
      responses:
        '200':
          description: The run
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/BenchmarkDetail'
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    delete:
      tags:
      - benchmarks
      summary: |-
        Cancels a queued or running run (202: no new flight starts, the flights in flight
        finish, the status becomes `cancelled` with the flights flown), or removes a stopped
        run and its report (204).
      operationId: cancelBenchmark
      parameters:
      - name: id
        in: path
        description: Benchmark run id
        required: true
        schema:
          type: string
      responses:
        '202':
          description: Cancelling; the summary at the time of the request
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/BenchmarkSummary'
        '204':
          description: The stopped run and its report are removed
        '401':
          description: 'The service has an API token and the request did not send it as `Authorization: Bearer TOKEN`'
          headers:
            WWW-Authenticate:
              schema:
                type: string
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/benchmarks/{id}/events:
    get:
      tags:
      - benchmarks
      summary: |-
        The progress of a run as server-sent events: `progress` events carrying the summary
        (`id`, `status`, `progress` in flights) after each flight, then one `end` event with
        the final status, and the stream closes. A stopped run answers its `end` event at once.
      operationId: getBenchmarkEvents
      parameters:
      - name: id
        in: path
        description: Benchmark run id
        required: true
        schema:
          type: string
      responses:
        '200':
          description: '`event: progress` / `event: end` with a BenchmarkSummary as `data`'
          content:
            text/event-stream:
              schema:
                $ref: '#/components/schemas/ProgressEvent'
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/campaigns:
    get:
      tags:
      - campaigns
      summary: The stored campaigns, oldest first, one page at a time.
      operationId: listCampaigns
      parameters:
      - name: offset
        in: query
        description: Items to skip (default 0).
        required: false
        schema:
          type: integer
          minimum: 0
      - name: limit
        in: query
        description: Items to answer at most (default 100, at most 1000).
        required: false
        schema:
          type: integer
          maximum: 1000
          minimum: 1
      responses:
        '200':
          description: One page of the stored campaigns
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/CampaignList'
        '422':
          description: '`offset` or `limit` is malformed or out of range'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    post:
      tags:
      - campaigns
      summary: Stores a campaign and queues it; its cases run on the service's workers, one campaign after another (with `--nats`, on the worker fleet).
      description: |-
        The document is checked as a whole before anything runs (422 `invalid-campaign` names
        the field); a case that a variation makes invalid is an `invalid` case, not an error.
        The service's limits (cases per campaign, state-steps per case, stored campaigns) answer 422 `limit`.
      operationId: createCampaign
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/CampaignSpec'
        required: true
      responses:
        '202':
          description: Stored and queued
          headers:
            Location:
              schema:
                type: string
              description: 'The campaign: `/v1/campaigns/{id}`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/CampaignSummary'
        '400':
          description: The body is not JSON; `field` is where the parser stopped
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '401':
          description: 'The service has an API token and the request did not send it as `Authorization: Bearer TOKEN`'
          headers:
            WWW-Authenticate:
              schema:
                type: string
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: The body exceeds the size limit
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: The body is not sent as `application/json`
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: The campaign is invalid (`invalid-campaign`, `field` names it) or exceeds a limit of the service (`limit`)
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/campaigns/{id}:
    get:
      tags:
      - campaigns
      summary: |-
        A campaign: status, progress, aggregates over every finished case and one page of the
        finished cases (`offset`, `limit`); with `Accept: text/csv` every finished case as CSV,
        with `Accept: application/vnd.apache.arrow.stream` as one Arrow record batch (the CSV's columns, typed).
      operationId: getCampaign
      parameters:
      - name: id
        in: path
        description: Campaign id
        required: true
        schema:
          type: string
      - name: offset
        in: query
        description: Items to skip (default 0).
        required: false
        schema:
          type: integer
          minimum: 0
      - name: limit
        in: query
        description: Items to answer at most (default 100, at most 1000).
        required: false
        schema:
          type: integer
          maximum: 1000
          minimum: 1
      responses:
        '200':
          description: The campaign
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/CampaignDetail'
            text/csv:
              schema:
                type: string
              example: |
                "index","status","success",...
                0,completed,true,...
            application/vnd.apache.arrow.stream:
              schema:
                $ref: '#/components/schemas/ArrowStream'
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '406':
          description: Neither JSON, CSV nor Arrow is acceptable to the client
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: '`offset` or `limit` is malformed or out of range'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
    delete:
      tags:
      - campaigns
      summary: |-
        Cancels a queued or running campaign (202: no new case starts, the cases running
        finish, the finished ones are kept; the status becomes `cancelled`), or removes a
        stopped campaign and its cases (204).
      operationId: cancelCampaign
      parameters:
      - name: id
        in: path
        description: Campaign id
        required: true
        schema:
          type: string
      responses:
        '202':
          description: Cancelling; the summary at the time of the request
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/CampaignSummary'
        '204':
          description: The stopped campaign and its cases are removed
        '401':
          description: 'The service has an API token and the request did not send it as `Authorization: Bearer TOKEN`'
          headers:
            WWW-Authenticate:
              schema:
                type: string
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/campaigns/{id}/events:
    get:
      tags:
      - campaigns
      summary: |-
        The progress of a campaign as server-sent events: `progress` events carrying the
        summary (`id`, `status`, `progress`) as it changes, then one `end` event with the final
        status, and the stream closes. A stopped campaign answers its `end` event at once.
      operationId: getCampaignEvents
      parameters:
      - name: id
        in: path
        description: Campaign id
        required: true
        schema:
          type: string
      responses:
        '200':
          description: '`event: progress` / `event: end` with a CampaignSummary as `data`'
          content:
            text/event-stream:
              schema:
                $ref: '#/components/schemas/ProgressEvent'
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/campaigns/{id}/plot:
    get:
      tags:
      - figures
      summary: 'The campaign figure: a metric of the finished cases against a varied parameter, successes and failures apart (SVG).'
      operationId: plotCampaign
      parameters:
      - name: id
        in: path
        description: Campaign id
        required: true
        schema:
          type: string
      - name: parameter
        in: query
        description: 'The varied parameter on the x axis: a variation''s (first) path; default the first variation''s.'
        required: false
        schema:
          type: string
        example: /gains/zeta
      - name: metric
        in: query
        description: 'The metric on the y axis: `rms_error`, `max_abs_error` or `iae`, a dot, and `V`, `gamma` or `chi`; default `rms_error.chi`.'
        required: false
        schema:
          type: string
        example: rms_error.chi
      responses:
        '200':
          description: The figure
          content:
            image/svg+xml:
              schema:
                type: string
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: Unknown metric, no parameter to plot against, or no finished case with a numeric value of it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/campaigns/{id}/resume:
    post:
      tags:
      - campaigns
      summary: |-
        Queues a stopped campaign (`interrupted`, `cancelled` or `failed`) again; only its
        missing cases run, the finished ones are kept.
      operationId: resumeCampaign
      parameters:
      - name: id
        in: path
        description: Campaign id
        required: true
        schema:
          type: string
      responses:
        '202':
          description: Queued again
          headers:
            Location:
              schema:
                type: string
              description: 'The campaign: `/v1/campaigns/{id}`'
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/CampaignSummary'
        '401':
          description: 'The service has an API token and the request did not send it as `Authorization: Bearer TOKEN`'
          headers:
            WWW-Authenticate:
              schema:
                type: string
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '409':
          description: The campaign is queued or running, or every case has finished
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: The job store's database does not answer (`store-unavailable`); retry after `Retry-After` seconds, or on another replica
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
      security:
      - bearer: []
  /v1/channels:
    get:
      tags:
      - presets
      summary: 'The plant''s channels: the names every per-state and per-actuator object of the API uses.'
      operationId: listChannels
      responses:
        '200':
          description: The states and the actuators
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Channels'
  /v1/comparisons:
    post:
      tags:
      - simulations
      summary: Runs one scenario with the FTC and with the baseline controller and compares their errors.
      description: The scenario's `controller` is ignored; the request costs two runs of the compute budget.
      operationId: runComparison
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ScenarioDocument'
        required: true
      responses:
        '200':
          description: Both runs and the ratios of their errors
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Comparison'
        '400':
          description: The body is not JSON; `field` is where the parser stopped
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: The body exceeds the size limit
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: The body is not sent as `application/json`
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: The scenario is invalid (unknown field, out-of-range or non-finite value) or exceeds the compute budget; `field` names it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: Every worker is busy and the queue is full, or the run did not finish in time; retry later
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/fmus/{name}:
    get:
      tags:
      - fmus
      summary: |-
        Downloads an FMU (`FtcController` or `UavPlant`) when it has been built: FMI 2.0
        by default, FMI 3.0 with `?fmi_version=3`, both declaring Model Exchange and
        Co-Simulation; or the closed loop of both as an SSP 1.0 archive (`ClosedLoop`).
      operationId: downloadFmu
      parameters:
      - name: name
        in: path
        description: '`FtcController` or `UavPlant` (an FMU), or `ClosedLoop` (both wired as an SSP 1.0 archive)'
        required: true
        schema:
          type: string
        example: FtcController
      - name: fmi_version
        in: query
        description: '`2` (default) or `3`: the FMI version of the archive (FMUs only; the SSP holds the FMI 2.0 units).'
        required: false
        schema:
          $ref: '#/components/schemas/FmiVersion'
        example: '3'
      responses:
        '200':
          description: The FMU, or for `ClosedLoop` the SSP archive (zip archives)
          content:
            application/octet-stream: {}
            application/x-ssp-package: {}
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: '`fmi_version` is neither `2` nor `3`'
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/health:
    get:
      tags:
      - service
      summary: Health and version of the service.
      operationId: getHealth
      responses:
        '200':
          description: The service is up
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Health'
  /v1/plants:
    get:
      tags:
      - presets
      summary: The plants a scenario can fly.
      operationId: listPlants
      responses:
        '200':
          description: Every built-in plant
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: '#/components/schemas/PlantInfo'
  /v1/plants/{name}:
    get:
      tags:
      - presets
      summary: 'One built-in plant: its channels and its parameters, to start a scenario from.'
      operationId: getPlant
      parameters:
      - name: name
        in: path
        description: Plant name
        required: true
        schema:
          type: string
        example: quadrotor
      responses:
        '200':
          description: The plant as a document
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/PlantDescription'
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/plots:
    post:
      tags:
      - figures
      summary: Runs one scenario and draws a figure of it in the paper's layout, as SVG.
      description: |-
        The same validation, compute budget and workers as `POST /v1/simulations`; the
        comparison runs the scenario with both controllers and costs two runs of the budget.
      operationId: plotScenario
      parameters:
      - name: figure
        in: query
        description: |-
          `tracking` (V, gamma, chi and their reference model outputs), `estimates` (sigma^
          against the true sigma), `controls` (T, n, mu with their limits) or `comparison`
          (FTC and baseline on the tracking panels).
        required: true
        schema:
          type: string
          description: The figures of one scenario.
          enum:
          - tracking
          - estimates
          - controls
          - comparison
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ScenarioDocument'
        required: true
      responses:
        '200':
          description: The figure
          content:
            image/svg+xml:
              schema:
                type: string
        '400':
          description: The body is not JSON; `field` is where the parser stopped
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: The body exceeds the size limit
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: The body is not sent as `application/json`
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: The scenario is invalid (unknown field, out-of-range or non-finite value) or exceeds the compute budget; `field` names it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: Every worker is busy and the queue is full, or the run did not finish in time; retry later
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/presets:
    get:
      tags:
      - presets
      summary: The presets a scenario document can start from.
      operationId: listPresets
      responses:
        '200':
          description: Every preset
          content:
            application/json:
              schema:
                type: array
                items:
                  $ref: '#/components/schemas/PresetInfo'
  /v1/presets/{name}:
    get:
      tags:
      - presets
      summary: The complete scenario of a preset, to edit and post back.
      operationId: getPreset
      parameters:
      - name: name
        in: path
        description: Preset name
        required: true
        schema:
          type: string
        example: paper
      responses:
        '200':
          description: The preset as a complete scenario
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Scenario'
        '404':
          description: No such thing; `detail` says what exists or how to build it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/ready:
    get:
      tags:
      - service
      summary: |-
        Readiness for a load balancer: 200 while the job store answers, 503 (`store-unavailable`)
        while it does not, so that requests go to the replicas that can take them.
      operationId: getReadiness
      responses:
        '200':
          description: The service takes work
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/Readiness'
        '503':
          description: The job store does not answer
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
  /v1/simulations:
    post:
      tags:
      - simulations
      summary: |-
        Runs one scenario and returns its result: JSON by default, CSV for `Accept: text/csv`,
        an Arrow IPC stream for `Accept: application/vnd.apache.arrow.stream`.
      description: |-
        Results hold one sample per `output_interval` (default: every step, 60,001 samples for
        the paper); enlarge `output_interval` to get less. Metrics always use every step.

        Arrow: `time` and every signal as Float64 columns, batches of 8192 samples sent while
        the run computes; units in the schema (field metadata `unit`, schema metadata
        `units`); `status`, `metrics`, `solver_stats` (and `diverged_at`, `message`) in the
        custom metadata of the last batch. A client that disconnects stops the run.
      operationId: runSimulation
      requestBody:
        content:
          application/json:
            schema:
              $ref: '#/components/schemas/ScenarioDocument'
        required: true
      responses:
        '200':
          description: The run, completed or diverged (see `status`)
          content:
            application/json:
              schema:
                $ref: '#/components/schemas/SimResult'
            text/csv:
              schema:
                type: string
              example: |
                "time","V",...
                0,300,...
            application/vnd.apache.arrow.stream:
              schema:
                $ref: '#/components/schemas/ArrowStream'
        '400':
          description: The body is not JSON; `field` is where the parser stopped
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '406':
          description: Neither JSON, CSV nor Arrow is acceptable to the client
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '413':
          description: The body exceeds the size limit
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '415':
          description: The body is not sent as `application/json`
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '422':
          description: The scenario is invalid (unknown field, out-of-range or non-finite value) or exceeds the compute budget; `field` names it
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '503':
          description: Every worker is busy and the queue is full, or the run did not finish in time; retry later
          headers:
            Retry-After:
              schema:
                type: integer
              description: Seconds to wait before retrying
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
components:
  schemas:
    ActuatorFault:
      type: object
      description: One actuator's fault besides its LOE factor.
      properties:
        stuck_at:
          type:
          - number
          - 'null'
          format: double
          description: 'From this time (s) on, the delivered command stays at its value then (null: never).'
          default: null
        bias:
          oneOf:
          - $ref: '#/components/schemas/Signal'
            description: 'Added to the delivered command, in the actuator''s unit (N, 1, rad) (null: none).'
          - type: 'null'
          default: null
      additionalProperties: false
    Aggregates:
      type: object
      description: The campaign's aggregates over its finished cases.
      required:
      - finished
      - completed
      - diverged
      - invalid
      - failed
      - successes
      - success_rate
      - worst_cases
      properties:
        finished:
          type: integer
          description: Cases finished, whatever their status.
          minimum: 0
        completed:
          type: integer
          description: Cases that reached their end.
          minimum: 0
        diverged:
          type: integer
          description: Cases that diverged.
          minimum: 0
        invalid:
          type: integer
          description: Cases whose variation made the scenario invalid; `message` says why.
          minimum: 0
        failed:
          type: integer
          description: Cases that could not be run (a fleet gave up on their batch); `message` says why.
          minimum: 0
        successes:
          type: integer
          description: Cases completed within the campaign's success criterion.
          minimum: 0
        success_rate:
          type: number
          format: double
          description: '`successes / finished` (0 when nothing finished).'
        rms_error:
          oneOf:
          - $ref: '#/components/schemas/PerState_Statistic'
            description: Over completed cases; null until one completes.
          - type: 'null'
        max_abs_error:
          oneOf:
          - $ref: '#/components/schemas/PerState_Statistic'
            description: '`max |e|`, over completed cases; null until one completes.'
          - type: 'null'
        iae:
          oneOf:
          - $ref: '#/components/schemas/PerState_Statistic'
            description: The integral of `|e|`, over completed cases; null until one completes.
          - type: 'null'
        worst_cases:
          type: array
          items:
            type: integer
            minimum: 0
          description: |-
            Up to ten case indices, worst first: failures (invalid, diverged, failed, missed
            criterion), then by RMS heading error.
    ArrowStream:
      type: string
      description: An Arrow IPC stream (binary)
      contentMediaType: application/vnd.apache.arrow.stream
    BenchDesign:
      type: string
      description: A design of this project, as the core flies it.
      enum:
      - paper
      - robust
      - baseline
    BenchmarkDetail:
      allOf:
      - $ref: '#/components/schemas/BenchmarkSummary'
      - type: object
        required:
        - request
        - report
        properties:
          request:
            $ref: '#/components/schemas/BenchmarkRequest'
          report:
            oneOf:
            - $ref: '#/components/schemas/Report'
              description: The report `ftc benchmark` writes as `report.json` (null until the run completed).
            - type: 'null'
      description: A run with its request and, once completed, its report.
    BenchmarkList:
      type: object
      description: One page of the stored benchmark runs, oldest first.
      required:
      - total
      - offset
      - limit
      - benchmarks
      properties:
        total:
          type: integer
          description: Runs stored in all.
          minimum: 0
        offset:
          type: integer
          minimum: 0
        limit:
          type: integer
          minimum: 0
        benchmarks:
          type: array
          items:
            $ref: '#/components/schemas/BenchmarkSummary'
    BenchmarkRequest:
      type: object
      description: |-
        A run of the benchmark suite (`benchmarks/suite-v2.json`): what `ftc benchmark
        [--design ...] [--reduced] [--case ...]` flies.
      properties:
        designs:
          type: array
          items:
            $ref: '#/components/schemas/BenchDesign'
          description: The designs to fly, each once (default every one, in report order).
          default:
          - baseline
          - paper
          - robust
        reduced:
          type: boolean
          description: 'The reduced suite: the first flights of each case only.'
        cases:
          type: array
          items:
            type: string
          description: The suite's cases to fly, by name (default every case, in suite order).
      additionalProperties: false
    BenchmarkSummary:
      type: object
      description: 'A benchmark run without its report: what `POST`, the list and the events answer (`progress` counts its flights).'
      required:
      - id
      - status
      - progress
      properties:
        id:
          type: string
          example: 6f1c2b0e4d0a4b7e9b1f3a2c5d6e7f80
        status:
          $ref: '#/components/schemas/CampaignStatus'
        progress:
          $ref: '#/components/schemas/Progress'
        message:
          type:
          - string
          - 'null'
          description: Why the job failed, where it did.
    CampaignDetail:
      allOf:
      - $ref: '#/components/schemas/CampaignSummary'
      - type: object
        required:
        - spec
        - aggregates
        - offset
        - limit
        - cases
        properties:
          spec:
            $ref: '#/components/schemas/CampaignSpec'
            description: The campaign document as posted.
          aggregates:
            $ref: '#/components/schemas/Aggregates'
            description: Over every finished case, not only this page.
          offset:
            type: integer
            description: Position of the first case of this page among the finished cases (ordered by index).
            minimum: 0
          limit:
            type: integer
            description: Most cases this page may hold.
            minimum: 0
          cases:
            type: array
            items:
              $ref: '#/components/schemas/CaseOutcome'
            description: The finished cases of this page, by index.
      description: A campaign with its document, its aggregates over every finished case and one page of those cases.
    CampaignList:
      type: object
      description: One page of the stored campaigns, oldest first.
      required:
      - total
      - offset
      - limit
      - campaigns
      properties:
        total:
          type: integer
          description: Campaigns stored in all.
          minimum: 0
        offset:
          type: integer
          minimum: 0
        limit:
          type: integer
          minimum: 0
        campaigns:
          type: array
          items:
            $ref: '#/components/schemas/CampaignSummary'
    CampaignSpec:
      type: object
      description: A campaign as posted or read from a file.
      properties:
        scenario:
          type: object
          description: The base scenario document (every field optional, as for a single run).
        variations:
          type: array
          items:
            $ref: '#/components/schemas/Variation'
          description: What changes from case to case.
        samples:
          type:
          - integer
          - 'null'
          description: Draws per grid point when a variation is random (`uniform`, `normal`).
          minimum: 0
        seed:
          type: integer
          format: int64
          description: Seed of the random draws.
          minimum: 0
        success:
          $ref: '#/components/schemas/Success'
          description: When a case counts as a success.
      additionalProperties: false
    CampaignStatus:
      type: string
      description: Where a job is in its life.
      enum:
      - queued
      - running
      - completed
      - cancelled
      - failed
      - interrupted
    CampaignSummary:
      type: object
      description: 'A campaign without its cases: what `POST`, the list and the events answer (`progress` counts its cases).'
      required:
      - id
      - status
      - progress
      properties:
        id:
          type: string
          example: 6f1c2b0e4d0a4b7e9b1f3a2c5d6e7f80
        status:
          $ref: '#/components/schemas/CampaignStatus'
        progress:
          $ref: '#/components/schemas/Progress'
        message:
          type:
          - string
          - 'null'
          description: Why the job failed, where it did.
    CaseOutcome:
      type: object
      description: 'The result of one case: metrics, no trajectories.'
      required:
      - index
      - status
      - success
      - parameters
      properties:
        index:
          type: integer
          description: The case's position in the campaign (from 0).
          minimum: 0
        status:
          $ref: '#/components/schemas/CaseStatus'
          description: How it ended.
        success:
          type: boolean
          description: Completed and within the campaign's success criterion.
        parameters:
          type: object
          description: The value each varied path took, by path.
        metrics:
          oneOf:
          - $ref: '#/components/schemas/Metrics'
            description: The run's metrics (none when it did not run).
          - type: 'null'
        diverged_at:
          type:
          - number
          - 'null'
          format: double
          description: Time at which the run stopped, when it diverged (s).
        message:
          type:
          - string
          - 'null'
          description: Why it diverged, or why it did not run.
    CaseScore:
      type: object
      description: 'The score of a case: its flights aggregated.'
      required:
      - success_rate
      - flights
      - successes
      - completed
      - recovery
      properties:
        success_rate:
          type: number
          format: double
          description: Flights that completed within the case's criterion, over all flights.
        flights:
          type: integer
          description: Flights of the case.
          minimum: 0
        successes:
          type: integer
          description: Flights that completed within the case's criterion.
          minimum: 0
        completed:
          type: integer
          description: Flights that reached the end without diverging.
          minimum: 0
        rms_error:
          oneOf:
          - $ref: '#/components/schemas/PerState_f64'
            description: Mean over the completed flights of the RMS of `e = x - x_m` (SI, rad).
          - type: 'null'
        max_abs_error:
          oneOf:
          - $ref: '#/components/schemas/PerState_f64'
            description: Largest `|e|` over the completed flights (SI, rad).
          - type: 'null'
        loe_convergence:
          oneOf:
          - $ref: '#/components/schemas/PerActuator_EventTimes'
            description: |-
              Per actuator, time from a change of the true sigma until `|sigma^ - sigma|` stayed
              below 0.02 (eq. 9 converging); null when the controller reports no estimates.
          - type: 'null'
        loe_final_error:
          oneOf:
          - $ref: '#/components/schemas/PerActuator_f64'
            description: Largest `|sigma^ - sigma|` at the end over the completed flights.
          - type: 'null'
        recovery:
          $ref: '#/components/schemas/EventTimes'
          description: |-
            Time from each fault onset until `|e|` stayed within the recovery band
            (1 m/s, 0.05 deg, 0.1 deg), over the completed flights.
        saturation:
          oneOf:
          - $ref: '#/components/schemas/PerActuator_f64'
            description: Mean fraction of the flight each command sat at a limit, over the completed flights.
          - type: 'null'
        min_effectiveness:
          oneOf:
          - $ref: '#/components/schemas/PerActuator_f64'
            description: The smallest true LOE factor of each actuator among the successful flights.
          - type: 'null'
        fdi:
          oneOf:
          - $ref: '#/components/schemas/FdiScore'
            description: |-
              The fault flags over the completed flights; null when the controller has no
              `fault_*` outputs ("not reported") or no flight completed.
          - type: 'null'
    CaseStatus:
      type: string
      description: How a case ended.
      enum:
      - completed
      - diverged
      - invalid
      - failed
    ChannelInfo:
      type: object
      description: One channel of the plant.
      required:
      - name
      - unit
      - symbol
      - description
      properties:
        name:
          type: string
          description: Its name in scenario documents, results (JSON fields, CSV and Arrow columns) and the FMUs.
          example: gamma
        unit:
          type: string
          description: Its SI unit (`1` when dimensionless; angles in rad).
          example: rad
        symbol:
          type: string
          description: The paper's symbol.
          example: γ
        description:
          type: string
          description: What it is, in words.
          example: Flight-path angle
    ChannelNoise:
      type: object
      description: Noise of one measured channel (SI units, rad for angles).
      properties:
        sd:
          type: number
          format: double
          description: Standard deviation of the Gaussian part.
          default: 0.0
        bias:
          type: number
          format: double
          description: Constant bias.
          default: 0.0
      additionalProperties: false
    Channels:
      type: object
      description: The plant's states (eq. 25) and actuators (eq. 26), in the order of the paper's vectors.
      required:
      - states
      - actuators
      properties:
        states:
          type: array
          items:
            $ref: '#/components/schemas/ChannelInfo'
          description: V, gamma, chi.
        actuators:
          type: array
          items:
            $ref: '#/components/schemas/ChannelInfo'
          description: T, n, mu.
    Comparison:
      type: object
      description: One scenario flown by both controllers.
      required:
      - ftc
      - baseline
      - ratios
      properties:
        ftc:
          $ref: '#/components/schemas/SimResult'
          description: The run with the fault-tolerant controller.
        baseline:
          $ref: '#/components/schemas/SimResult'
          description: The run with the baseline controller (no fault information).
        ratios:
          $ref: '#/components/schemas/Ratios'
          description: How many times larger the baseline's errors are than the FTC's.
    ControllerKind:
      type: string
      description: Which control law closes the loop.
      enum:
      - ftc
      - baseline
    DesignReport:
      type: object
      description: 'The scorecard of one design: each case, and the headline over all of them.'
      required:
      - success_rate
      - flights
      - successes
      - cases_passed
      - cases
      properties:
        success_rate:
          type: number
          format: double
          description: Successful flights over all flights of the suite.
        flights:
          type: integer
          description: Flights over all cases.
          minimum: 0
        successes:
          type: integer
          description: Successful flights over all cases.
          minimum: 0
        cases_passed:
          type: integer
          description: Cases with every flight successful.
          minimum: 0
        cases:
          type: object
          description: The score of each case, by name.
          additionalProperties:
            $ref: '#/components/schemas/CaseScore'
          propertyNames:
            type: string
    Detection:
      type: object
      description: The detection of one fault onset.
      required:
      - actuator
      - fault_at
      - detected_at
      - detection_time
      - isolated
      properties:
        actuator:
          type: string
          description: '`"T"`, `"n"` or `"mu"`.'
        fault_at:
          type: number
          format: double
          description: Last time the actuator was healthy before it turned faulty (s).
        detected_at:
          type:
          - number
          - 'null'
          format: double
          description: First time its flag was up while it was faulty (s); null if never.
        detection_time:
          type:
          - number
          - 'null'
          format: double
          description: '`detected_at - fault_at` (s).'
        isolated:
          type: boolean
          description: Detected, with no healthy actuator's flag up at that time.
    EquationActuator:
      type: object
      description: 'An actuator: `u_i`, delivered as `sigma_i u_i` (eq. 2).'
      required:
      - name
      - trim
      properties:
        name:
          type: string
          description: 'The name in the equations: there it stands for the delivered value `sigma_i u_i`.'
        unit:
          type: string
          description: Its unit (`1` when dimensionless).
        min:
          oneOf:
          - $ref: '#/components/schemas/Quantity'
            description: Lower command limit (none by default).
          - type: 'null'
        max:
          oneOf:
          - $ref: '#/components/schemas/Quantity'
            description: Upper command limit (none by default).
          - type: 'null'
        trim:
          $ref: '#/components/schemas/Quantity'
          description: |-
            The command at the initial state (the input filter's `u_n(0)`, eq. 19); it may use
            the states, at their initial values.
        description:
          type: string
          description: What the actuator is, in words.
      additionalProperties: false
    EquationPlant:
      type: object
      description: A plant of the paper's class, `x' = f(x, sigma u) + d(t)`, as a document.
      required:
      - name
      - states
      - actuators
      - f
      properties:
        name:
          type: string
          description: The plant's name (the scenario's `plant.name`, the results' `plant`).
        description:
          type: string
          description: What the plant is, in words.
        states:
          type: array
          items:
            $ref: '#/components/schemas/EquationState'
          description: The states `x`, in order.
        actuators:
          type: array
          items:
            $ref: '#/components/schemas/EquationActuator'
          description: As many as the states (`r = m`).
        parameters:
          type: object
          description: 'Named constants: numbers, or expressions in other parameters.'
          additionalProperties:
            $ref: '#/components/schemas/Quantity'
          propertyNames:
            type: string
        f:
          type: object
          description: The rate of each state, by the state's name.
          additionalProperties:
            type: string
          propertyNames:
            type: string
        saturate:
          type: boolean
          description: |-
            Whether the actuators clamp the command to their limits (`min`, `max`), as a built-in
            plant's `saturate` (off by default).
        gains:
          type: object
          description: |-
            Gains for this plant, merged key by key over the defaults as a scenario's `gains`
            (the scenario's own `gains` merge over these).
          additionalProperties: {}
          propertyNames:
            type: string
      additionalProperties: false
    EquationState:
      type: object
      description: 'A state: `x_i`.'
      required:
      - name
      - initial
      properties:
        name:
          type: string
          description: The name in the equations.
        unit:
          type: string
          description: Its unit (`1` when dimensionless).
        initial:
          $ref: '#/components/schemas/Quantity'
          description: Its initial value `x_i(0)`.
        min:
          oneOf:
          - $ref: '#/components/schemas/Quantity'
            description: The state must stay above this (the domain of `f`; none by default).
          - type: 'null'
        max:
          oneOf:
          - $ref: '#/components/schemas/Quantity'
            description: The state must stay below this (none by default).
          - type: 'null'
        description:
          type: string
          description: What the state is, in words.
      additionalProperties: false
    EventTimes:
      type: object
      description: |-
        How a kind of event (a fault onset) settled over a case's completed flights: how
        many there were, how many settled, and the mean and largest time they took.
      required:
      - events
      - settled
      properties:
        events:
          type: integer
          description: Events over the completed flights.
          minimum: 0
        settled:
          type: integer
          description: Of `events`, those that settled.
          minimum: 0
        mean:
          type:
          - number
          - 'null'
          format: double
          description: Mean time to settle over the events that settled (s); null when none did.
        worst:
          type:
          - number
          - 'null'
          format: double
          description: Largest time to settle over the events that settled (s); null when none did.
    ExecutorHealth:
      type: object
      description: Whether the executor can run campaigns right now.
      required:
      - executor
      - connected
      properties:
        executor:
          type: string
          description: '`local` (the service''s own threads) or `nats` (a worker fleet).'
          example: local
        connected:
          type: boolean
          description: 'False while the fleet''s server is unreachable: campaigns wait, single runs still work.'
    FalseAlarms:
      type: object
      description: |-
        Flags raised on healthy actuators: how many, and how long they stayed up in total
        (until they were lowered, or their actuator turned faulty).
      required:
      - count
      - time
      properties:
        count:
          type: integer
          format: int32
          description: Flags raised.
          minimum: 0
        time:
          type: number
          format: double
          description: Total time (s).
        wrong_actuator:
          type: integer
          format: int32
          description: |-
            Of `count`, the flags raised while another actuator was faulty (a wrong isolation
            rather than an alarm on a healthy aircraft).
          minimum: 0
    Fdi:
      type: object
      description: |-
        The score of the fault flags against the true LOE factors: an actuator counts as
        faulty while its true loss of effectiveness `1 - sigma` is at or above the rule's
        threshold.
      required:
      - false_alarms
      - detections
      properties:
        false_alarms:
          $ref: '#/components/schemas/FalseAlarms'
          description: Flags raised on an actuator while it was healthy.
        detections:
          type: array
          items:
            $ref: '#/components/schemas/Detection'
          description: One entry per fault onset (an actuator turning faulty), in time order.
    FdiRule:
      type: object
      description: The detection rule's parameters (`gains.fdi`).
      properties:
        threshold:
          type: number
          format: double
          description: |-
            Estimated loss of effectiveness `1 - sigma^` at or above which an actuator counts
            as faulty, once it has held for `persistence`.
          default: 0.2
        persistence:
          type: number
          format: double
          description: |-
            How long (s) the estimate must stay beyond the threshold (or back within it, less
            the hysteresis) before the flag changes.
          default: 0.25
        hysteresis:
          type: number
          format: double
          description: The flag is lowered only when `1 - sigma^` stays below `threshold - hysteresis`.
          default: 0.08
      additionalProperties: false
    FdiScore:
      type: object
      description: |-
        How a controller's fault flags did over a case's completed flights, against the true
        faults (`1 - sigma >= FAULT_THRESHOLD`).
      required:
      - detection
      - isolated
      - wrong_actuator
      - false_alarms
      - false_alarm_time
      properties:
        detection:
          $ref: '#/components/schemas/PerActuator_EventTimes'
          description: |-
            Per actuator, per fault onset: the time until that actuator's flag was up
            (`settled` counts the onsets detected).
        isolated:
          type: integer
          description: Detections with no healthy actuator flagged at that time, of all detections.
          minimum: 0
        wrong_actuator:
          type: integer
          description: Flags raised on a healthy actuator while another was faulty (a wrong isolation).
          minimum: 0
        false_alarms:
          type: integer
          description: Flags raised on a healthy actuator while none was faulty.
          minimum: 0
        false_alarm_time:
          type: number
          format: double
          description: Mean over the flights of the time flags were up on healthy actuators (s).
    FmiVersion:
      type: string
      description: Which FMI version of an archive to answer.
      enum:
      - '2'
      - '3'
    Gains:
      type: object
      description: |-
        Every gain of eq. (8)-(11), (19)-(21) and Remark 1, with the paper's values as default.
        Matrices `A`, `K` and `P` are diagonal and given by their diagonals.
      properties:
        gamma1:
          type: number
          format: double
          description: Adaptation gain gamma1 of the LOE estimate, eq. (9).
          default: 2.0
        G:
          type: number
          format: double
          description: Growth rate G of the sliding gain m, eq. (11).
          default: 1000.0
        delta0:
          type: number
          format: double
          description: delta0 of Remark 1 (smoothing of the sliding term).
          default: 5.0
        delta1:
          type: number
          format: double
          description: delta1 of Remark 1 (the paper leaves it open; 0 by default).
          default: 0.0
        zeta:
          type: number
          format: double
          description: Bandwidth zeta of the input filter, eq. (19).
          default: 50.0
        A:
          type: array
          items:
            type: number
            format: double
          description: Diagonal of the Hurwitz matrix A of the auxiliary system, eq. (8).
          default:
          - -2.0
          - -2.0
          - -2.0
          maxItems: 3
          minItems: 3
        K:
          type: array
          items:
            type: number
            format: double
          description: Diagonal of the tracking gain K, eq. (21); the estimated error obeys e^' = -K e^.
          default:
          - 1.0
          - 1.0
          - 1.0
          maxItems: 3
          minItems: 3
        P:
          type: array
          items:
            type: number
            format: double
          description: Diagonal of P = P^T > 0 in eq. (9)-(10).
          default:
          - 0.3
          - 1800.0
          - 2000.0
          maxItems: 3
          minItems: 3
        a_V:
          type: number
          format: double
          description: Bandwidth a_V of the airspeed reference model (1/s).
          default: 1.0
        m0:
          type: number
          format: double
          description: Initial sliding gain m(0) > 0, eq. (11).
          default: 0.15
        m_max:
          type:
          - number
          - 'null'
          format: double
          description: Upper bound on the sliding gain m (not in the paper; null = unbounded).
          default: null
        sigma_min:
          type: array
          items:
            type: number
            format: double
          description: Lower projection bounds of sigma^, eq. (9).
          default:
          - 0.2
          - 0.2
          - 0.2
          maxItems: 3
          minItems: 3
        sigma_max:
          type: array
          items:
            type: number
            format: double
          description: Upper projection bounds of sigma^, eq. (9).
          default:
          - 1.2
          - 1.2
          - 1.2
          maxItems: 3
          minItems: 3
        sigma_hat0:
          type: array
          items:
            type: number
            format: double
          description: Initial LOE estimate sigma^(0).
          default:
          - 1.0
          - 1.0
          - 1.0
          maxItems: 3
          minItems: 3
        command_limits:
          type: boolean
          description: |-
            Limit the command to the plant's T in [0, T_max], |n| <= n_max, |mu| <= mu_max, with
            the input filter (eq. 19) and the auxiliary system fed the limited command (not in
            the paper; false = the paper's unlimited law).
          default: false
        predict_measurement:
          type: boolean
          description: |-
            In a communication step of the sampled loop, extrapolate the held measurement with
            the model, `x(t) = x_k + (t - t_k) f(x_k, u_k, sigma^_k)`, instead of holding it, so
            that x~ does not ramp with the plant's motion over the step; an output read before the
            new measurement is set (a Jacobi master) takes the law at that extrapolation (not in
            the paper; no effect in continuous mode).
          default: false
        filtered_regressor:
          type: boolean
          description: |-
            Scale the regressor `g1 = df/dsigma = H diag(u)` of eq. (9) by the filtered command
            `u_n` (eq. 19) instead of `u`, so that measurement noise, to which `u` reacts at once,
            does not bias sigma^ (not in the paper).
          default: false
        fdi:
          $ref: '#/components/schemas/FdiRule'
          description: |-
            The fault detection and isolation rule on sigma^ (docs/designs.md, Fault detection
            and isolation); it only flags,
            the loop does not depend on it.
          default:
            hysteresis: 0.08
            persistence: 0.25
            threshold: 0.2
        governor:
          type: boolean
          description: |-
            Bound the reference models' commands to what the aircraft delivers with the
            estimated effectiveness and the command limits (docs/designs.md, The reference
            governor; not in the paper): signals `r_gov_*`, metrics `mission_error`.
          default: false
      additionalProperties: false
    Health:
      type: object
      description: The service is up, and how much it computes at once.
      required:
      - status
      - version
      - workers
      - queue
      - in_flight
      - response_memory
      - campaigns
      - store
      properties:
        status:
          type: string
          description: |-
            `ok`, or `degraded` while the campaigns' worker fleet is unreachable (campaigns
            wait and resume when it is back; single runs still work) or while the store holds
            damaged campaigns (`store`).
          example: ok
        version:
          type: string
          description: Version of the service (and of the core library it runs).
          example: 0.1.0
        workers:
          type: integer
          description: Simulations that run at once.
          minimum: 0
        queue:
          type: integer
          description: Simulations that may wait for a worker before requests are turned away with 503.
          minimum: 0
        in_flight:
          type: integer
          description: Simulations running or waiting right now (not those paused while their client does not read).
          minimum: 0
        response_memory:
          type: integer
          description: Bytes of response memory the responses in flight reserve now (at most `--response-memory`).
          minimum: 0
        campaigns:
          $ref: '#/components/schemas/ExecutorHealth'
          description: What runs the campaigns, and whether it is reachable.
        store:
          $ref: '#/components/schemas/StoreHealth'
          description: |-
            The job store: checked when the service started (it does not start on a damaged
            file), and whether its database answers now.
    Metrics:
      type: object
      description: The metrics of a run, over e = x - x_m.
      required:
      - rms_error
      - max_abs_error
      - iae
      - sigma_hat_final
      - sigma_convergence
      - saturation
      - recovery
      properties:
        rms_error:
          $ref: '#/components/schemas/PerState_f64'
          description: '`sqrt(int e^2 dt / T)` over the run (trapezoidal).'
        max_abs_error:
          $ref: '#/components/schemas/PerState_f64'
          description: '`max |e|` over the run, per state.'
        iae:
          $ref: '#/components/schemas/PerState_f64'
          description: Integral of |e| over time (trapezoidal).
        sigma_hat_final:
          $ref: '#/components/schemas/PerActuator_f64'
          description: The estimate `sigma^` at the end of the run (eq. 9), per actuator.
        sigma_convergence:
          $ref: '#/components/schemas/PerActuator_Vec_Convergence'
          description: Convergence of sigma^ after each change of the true sigma (tolerance 0.02).
        saturation:
          $ref: '#/components/schemas/PerActuator_f64'
          description: |-
            Per actuator, the fraction of the run its command sat at (or beyond) a limit:
            T at 0 or T_max, |n| at n_max, |mu| at mu_max.
        recovery:
          type: array
          items:
            $ref: '#/components/schemas/Recovery'
          description: |-
            Recovery of the tracking after each fault onset (any sigma starting to change):
            when |e| was back within the band (1 m/s in V, 0.05 deg in gamma, 0.1 deg in chi)
            on every channel for good.
        fdi:
          $ref: '#/components/schemas/Fdi'
          description: |-
            Fault detection and isolation (the rule of `gains.fdi`): each fault onset, whether and when
            its flag was raised, and the flags raised on healthy actuators.
        mission_error:
          oneOf:
          - $ref: '#/components/schemas/MissionError'
            description: |-
              With `gains.governor`: how far the flight departs from the mission, `x` against the
              reference models' response to the mission's commands (the tracking metrics above
              are against the governed reference).
          - type: 'null'
    MissionError:
      anyOf:
      - type: object
        title: uav
        required:
        - V
        - gamma
        - chi
        - final
        properties:
          V:
            type: number
            format: double
            description: RMS of `V - V_m` (m/s).
          gamma:
            type: number
            format: double
            description: RMS of `gamma - gamma_m` (rad).
          chi:
            type: number
            format: double
            description: RMS of `chi - chi_m` (rad).
          final:
            $ref: '#/components/schemas/PerState_f64'
            description: '`x_m - x` at the end of the run: the final deficit (heading deficit in `chi`).'
      - type: object
        title: quadrotor
        required:
        - v_x
        - v_y
        - v_z
        - final
        properties:
          v_x:
            type: number
            format: double
            description: Velocity along x
          v_y:
            type: number
            format: double
            description: Velocity along y
          v_z:
            type: number
            format: double
            description: Climb rate
          final:
            $ref: '#/components/schemas/PerState_f64'
            description: '`x_m - x` at the end of the run: the final deficit (heading deficit in `chi`).'
      description: |-
        The price of the governed reference: RMS over the run of `x - x_m` with `x_m` the
        reference models' response to the mission's commands, and what is still missing at the end.
    Mode:
      type: string
      description: The closed-loop semantics (`docs/model.md` section 7).
      enum:
      - continuous
      - sampled
    Noise:
      anyOf:
      - type: object
        title: uav
        properties:
          V:
            $ref: '#/components/schemas/ChannelNoise'
            description: Noise on the measured airspeed V (m/s).
            default:
              bias: 0.0
              sd: 0.0
          gamma:
            $ref: '#/components/schemas/ChannelNoise'
            description: Noise on the measured flight-path angle gamma (rad).
            default:
              bias: 0.0
              sd: 0.0
          chi:
            $ref: '#/components/schemas/ChannelNoise'
            description: Noise on the measured heading chi (rad).
            default:
              bias: 0.0
              sd: 0.0
          seed:
            type: integer
            format: int64
            description: Seed of the ChaCha8 draws.
            default: 0
            minimum: 0
          rate:
            type: number
            format: double
            description: Draws per second (Hz); each is held until the next.
            default: 100.0
        additionalProperties: false
      - type: object
        title: quadrotor
        properties:
          v_x:
            $ref: '#/components/schemas/ChannelNoise'
            description: Velocity along x
            default:
              bias: 0.0
              sd: 0.0
          v_y:
            $ref: '#/components/schemas/ChannelNoise'
            description: Velocity along y
            default:
              bias: 0.0
              sd: 0.0
          v_z:
            $ref: '#/components/schemas/ChannelNoise'
            description: Climb rate
            default:
              bias: 0.0
              sd: 0.0
          seed:
            type: integer
            format: int64
            description: Seed of the ChaCha8 draws.
            default: 0
            minimum: 0
          rate:
            type: number
            format: double
            description: Draws per second (Hz); each is held until the next.
            default: 100.0
        additionalProperties: false
      description: 'The scenario''s `noise` section: per measured state, the seed and the draw rate.'
    Normal:
      type: object
      description: A normal distribution.
      required:
      - mean
      - sd
      properties:
        mean:
          type: number
          format: double
          description: The mean, in the varied parameter's unit.
        sd:
          type: number
          format: double
          description: The standard deviation, in the same unit (at least 0).
      additionalProperties: false
    Paths:
      oneOf:
      - type: string
        description: One pointer.
      - type: array
        items:
          type: string
        description: Several pointers that take the same value.
      description: One JSON Pointer, or several that take the same value.
    PerActuator_ActuatorFault:
      anyOf:
      - type: object
        title: uav
        required:
        - T
        - n
        - mu
        properties:
          T:
            $ref: '#/components/schemas/ActuatorFault'
            description: Thrust
          n:
            $ref: '#/components/schemas/ActuatorFault'
            description: Load factor
          mu:
            $ref: '#/components/schemas/ActuatorFault'
            description: Bank angle
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - T
        - phi
        - theta
        properties:
          T:
            $ref: '#/components/schemas/ActuatorFault'
            description: Collective thrust
          phi:
            $ref: '#/components/schemas/ActuatorFault'
            description: Roll command
          theta:
            $ref: '#/components/schemas/ActuatorFault'
            description: Pitch command
        additionalProperties: false
      description: One value per actuator.
    PerActuator_ActuatorFaultDocument:
      anyOf:
      - type: object
        title: uav
        properties:
          T:
            $ref: '#/components/schemas/ActuatorFault'
            description: Thrust
          n:
            $ref: '#/components/schemas/ActuatorFault'
            description: Load factor
          mu:
            $ref: '#/components/schemas/ActuatorFault'
            description: Bank angle
        additionalProperties: false
      - type: object
        title: quadrotor
        properties:
          T:
            $ref: '#/components/schemas/ActuatorFault'
            description: Collective thrust
          phi:
            $ref: '#/components/schemas/ActuatorFault'
            description: Roll command
          theta:
            $ref: '#/components/schemas/ActuatorFault'
            description: Pitch command
        additionalProperties: false
      description: One value per actuator.
    PerActuator_EventTimes:
      anyOf:
      - type: object
        title: uav
        required:
        - T
        - n
        - mu
        properties:
          T:
            $ref: '#/components/schemas/EventTimes'
            description: Thrust
          n:
            $ref: '#/components/schemas/EventTimes'
            description: Load factor
          mu:
            $ref: '#/components/schemas/EventTimes'
            description: Bank angle
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - T
        - phi
        - theta
        properties:
          T:
            $ref: '#/components/schemas/EventTimes'
            description: Collective thrust
          phi:
            $ref: '#/components/schemas/EventTimes'
            description: Roll command
          theta:
            $ref: '#/components/schemas/EventTimes'
            description: Pitch command
        additionalProperties: false
      description: One value per actuator.
    PerActuator_Signal:
      anyOf:
      - type: object
        title: uav
        required:
        - T
        - n
        - mu
        properties:
          T:
            $ref: '#/components/schemas/Signal'
            description: Thrust
          n:
            $ref: '#/components/schemas/Signal'
            description: Load factor
          mu:
            $ref: '#/components/schemas/Signal'
            description: Bank angle
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - T
        - phi
        - theta
        properties:
          T:
            $ref: '#/components/schemas/Signal'
            description: Collective thrust
          phi:
            $ref: '#/components/schemas/Signal'
            description: Roll command
          theta:
            $ref: '#/components/schemas/Signal'
            description: Pitch command
        additionalProperties: false
      description: One value per actuator.
    PerActuator_SignalDocument:
      anyOf:
      - type: object
        title: uav
        properties:
          T:
            $ref: '#/components/schemas/Signal'
            description: Thrust
          n:
            $ref: '#/components/schemas/Signal'
            description: Load factor
          mu:
            $ref: '#/components/schemas/Signal'
            description: Bank angle
        additionalProperties: false
      - type: object
        title: quadrotor
        properties:
          T:
            $ref: '#/components/schemas/Signal'
            description: Collective thrust
          phi:
            $ref: '#/components/schemas/Signal'
            description: Roll command
          theta:
            $ref: '#/components/schemas/Signal'
            description: Pitch command
        additionalProperties: false
      description: One value per actuator.
    PerActuator_Vec_Convergence:
      anyOf:
      - type: object
        title: uav
        required:
        - T
        - n
        - mu
        properties:
          T:
            type: array
            items:
              type: object
              description: How long sigma^ took to settle after a change of the true sigma.
              required:
              - fault_at
              properties:
                fault_at:
                  type: number
                  format: double
                  description: Last time the true LOE factor held its old value (s).
                converged_at:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: First time after which |sigma^ - sigma| stayed below the tolerance until the next change (s); null if never.
                time_to_converge:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: '`converged_at - fault_at` (s).'
            description: Thrust
          n:
            type: array
            items:
              type: object
              description: How long sigma^ took to settle after a change of the true sigma.
              required:
              - fault_at
              properties:
                fault_at:
                  type: number
                  format: double
                  description: Last time the true LOE factor held its old value (s).
                converged_at:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: First time after which |sigma^ - sigma| stayed below the tolerance until the next change (s); null if never.
                time_to_converge:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: '`converged_at - fault_at` (s).'
            description: Load factor
          mu:
            type: array
            items:
              type: object
              description: How long sigma^ took to settle after a change of the true sigma.
              required:
              - fault_at
              properties:
                fault_at:
                  type: number
                  format: double
                  description: Last time the true LOE factor held its old value (s).
                converged_at:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: First time after which |sigma^ - sigma| stayed below the tolerance until the next change (s); null if never.
                time_to_converge:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: '`converged_at - fault_at` (s).'
            description: Bank angle
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - T
        - phi
        - theta
        properties:
          T:
            type: array
            items:
              type: object
              description: How long sigma^ took to settle after a change of the true sigma.
              required:
              - fault_at
              properties:
                fault_at:
                  type: number
                  format: double
                  description: Last time the true LOE factor held its old value (s).
                converged_at:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: First time after which |sigma^ - sigma| stayed below the tolerance until the next change (s); null if never.
                time_to_converge:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: '`converged_at - fault_at` (s).'
            description: Collective thrust
          phi:
            type: array
            items:
              type: object
              description: How long sigma^ took to settle after a change of the true sigma.
              required:
              - fault_at
              properties:
                fault_at:
                  type: number
                  format: double
                  description: Last time the true LOE factor held its old value (s).
                converged_at:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: First time after which |sigma^ - sigma| stayed below the tolerance until the next change (s); null if never.
                time_to_converge:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: '`converged_at - fault_at` (s).'
            description: Roll command
          theta:
            type: array
            items:
              type: object
              description: How long sigma^ took to settle after a change of the true sigma.
              required:
              - fault_at
              properties:
                fault_at:
                  type: number
                  format: double
                  description: Last time the true LOE factor held its old value (s).
                converged_at:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: First time after which |sigma^ - sigma| stayed below the tolerance until the next change (s); null if never.
                time_to_converge:
                  type:
                  - number
                  - 'null'
                  format: double
                  description: '`converged_at - fault_at` (s).'
            description: Pitch command
        additionalProperties: false
      description: One value per actuator.
    PerActuator_f64:
      anyOf:
      - type: object
        title: uav
        required:
        - T
        - n
        - mu
        properties:
          T:
            type: number
            format: double
            description: Thrust
          n:
            type: number
            format: double
            description: Load factor
          mu:
            type: number
            format: double
            description: Bank angle
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - T
        - phi
        - theta
        properties:
          T:
            type: number
            format: double
            description: Collective thrust
          phi:
            type: number
            format: double
            description: Roll command
          theta:
            type: number
            format: double
            description: Pitch command
        additionalProperties: false
      description: One value per actuator.
    PerState_Option_f64:
      anyOf:
      - type: object
        title: uav
        required:
        - V
        - gamma
        - chi
        properties:
          V:
            oneOf:
            - type: 'null'
            - type: number
              format: double
            description: Airspeed
          gamma:
            oneOf:
            - type: 'null'
            - type: number
              format: double
            description: Flight-path angle
          chi:
            oneOf:
            - type: 'null'
            - type: number
              format: double
            description: Heading
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - v_x
        - v_y
        - v_z
        properties:
          v_x:
            oneOf:
            - type: 'null'
            - type: number
              format: double
            description: Velocity along x
          v_y:
            oneOf:
            - type: 'null'
            - type: number
              format: double
            description: Velocity along y
          v_z:
            oneOf:
            - type: 'null'
            - type: number
              format: double
            description: Climb rate
        additionalProperties: false
      description: One value per state channel (SI units, rad for angles).
    PerState_SensorFault:
      anyOf:
      - type: object
        title: uav
        required:
        - V
        - gamma
        - chi
        properties:
          V:
            $ref: '#/components/schemas/SensorFault'
            description: Airspeed
          gamma:
            $ref: '#/components/schemas/SensorFault'
            description: Flight-path angle
          chi:
            $ref: '#/components/schemas/SensorFault'
            description: Heading
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - v_x
        - v_y
        - v_z
        properties:
          v_x:
            $ref: '#/components/schemas/SensorFault'
            description: Velocity along x
          v_y:
            $ref: '#/components/schemas/SensorFault'
            description: Velocity along y
          v_z:
            $ref: '#/components/schemas/SensorFault'
            description: Climb rate
        additionalProperties: false
      description: One value per state channel (SI units, rad for angles).
    PerState_SensorFaultDocument:
      anyOf:
      - type: object
        title: uav
        properties:
          V:
            $ref: '#/components/schemas/SensorFault'
            description: Airspeed
          gamma:
            $ref: '#/components/schemas/SensorFault'
            description: Flight-path angle
          chi:
            $ref: '#/components/schemas/SensorFault'
            description: Heading
        additionalProperties: false
      - type: object
        title: quadrotor
        properties:
          v_x:
            $ref: '#/components/schemas/SensorFault'
            description: Velocity along x
          v_y:
            $ref: '#/components/schemas/SensorFault'
            description: Velocity along y
          v_z:
            $ref: '#/components/schemas/SensorFault'
            description: Climb rate
        additionalProperties: false
      description: One value per state channel (SI units, rad for angles).
    PerState_Signal:
      anyOf:
      - type: object
        title: uav
        required:
        - V
        - gamma
        - chi
        properties:
          V:
            $ref: '#/components/schemas/Signal'
            description: Airspeed
          gamma:
            $ref: '#/components/schemas/Signal'
            description: Flight-path angle
          chi:
            $ref: '#/components/schemas/Signal'
            description: Heading
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - v_x
        - v_y
        - v_z
        properties:
          v_x:
            $ref: '#/components/schemas/Signal'
            description: Velocity along x
          v_y:
            $ref: '#/components/schemas/Signal'
            description: Velocity along y
          v_z:
            $ref: '#/components/schemas/Signal'
            description: Climb rate
        additionalProperties: false
      description: One value per state channel (SI units, rad for angles).
    PerState_SignalDocument:
      anyOf:
      - type: object
        title: uav
        properties:
          V:
            $ref: '#/components/schemas/Signal'
            description: Airspeed
          gamma:
            $ref: '#/components/schemas/Signal'
            description: Flight-path angle
          chi:
            $ref: '#/components/schemas/Signal'
            description: Heading
        additionalProperties: false
      - type: object
        title: quadrotor
        properties:
          v_x:
            $ref: '#/components/schemas/Signal'
            description: Velocity along x
          v_y:
            $ref: '#/components/schemas/Signal'
            description: Velocity along y
          v_z:
            $ref: '#/components/schemas/Signal'
            description: Climb rate
        additionalProperties: false
      description: One value per state channel (SI units, rad for angles).
    PerState_Statistic:
      anyOf:
      - type: object
        title: uav
        required:
        - V
        - gamma
        - chi
        properties:
          V:
            type: object
            description: Mean, 95th percentile and worst (largest) value of a metric over completed cases.
            required:
            - mean
            - p95
            - worst
            properties:
              mean:
                type: number
                format: double
                description: The mean.
              p95:
                type: number
                format: double
                description: The 95th percentile (nearest rank).
              worst:
                type: number
                format: double
                description: The largest value.
          gamma:
            type: object
            description: Mean, 95th percentile and worst (largest) value of a metric over completed cases.
            required:
            - mean
            - p95
            - worst
            properties:
              mean:
                type: number
                format: double
                description: The mean.
              p95:
                type: number
                format: double
                description: The 95th percentile (nearest rank).
              worst:
                type: number
                format: double
                description: The largest value.
          chi:
            type: object
            description: Mean, 95th percentile and worst (largest) value of a metric over completed cases.
            required:
            - mean
            - p95
            - worst
            properties:
              mean:
                type: number
                format: double
                description: The mean.
              p95:
                type: number
                format: double
                description: The 95th percentile (nearest rank).
              worst:
                type: number
                format: double
                description: The largest value.
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - v_x
        - v_y
        - v_z
        properties:
          v_x:
            type: object
            description: Velocity along x
            required:
            - mean
            - p95
            - worst
            properties:
              mean:
                type: number
                format: double
                description: The mean.
              p95:
                type: number
                format: double
                description: The 95th percentile (nearest rank).
              worst:
                type: number
                format: double
                description: The largest value.
          v_y:
            type: object
            description: Velocity along y
            required:
            - mean
            - p95
            - worst
            properties:
              mean:
                type: number
                format: double
                description: The mean.
              p95:
                type: number
                format: double
                description: The 95th percentile (nearest rank).
              worst:
                type: number
                format: double
                description: The largest value.
          v_z:
            type: object
            description: Climb rate
            required:
            - mean
            - p95
            - worst
            properties:
              mean:
                type: number
                format: double
                description: The mean.
              p95:
                type: number
                format: double
                description: The 95th percentile (nearest rank).
              worst:
                type: number
                format: double
                description: The largest value.
        additionalProperties: false
      description: One value per state channel (SI units, rad for angles).
    PerState_f64:
      anyOf:
      - type: object
        title: uav
        required:
        - V
        - gamma
        - chi
        properties:
          V:
            type: number
            format: double
            description: Airspeed
          gamma:
            type: number
            format: double
            description: Flight-path angle
          chi:
            type: number
            format: double
            description: Heading
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - v_x
        - v_y
        - v_z
        properties:
          v_x:
            type: number
            format: double
            description: Velocity along x
          v_y:
            type: number
            format: double
            description: Velocity along y
          v_z:
            type: number
            format: double
            description: Climb rate
        additionalProperties: false
      description: One value per state channel (SI units, rad for angles).
    PerState_f64Document:
      anyOf:
      - type: object
        title: uav
        properties:
          V:
            type: number
            format: double
            description: Airspeed
          gamma:
            type: number
            format: double
            description: Flight-path angle
          chi:
            type: number
            format: double
            description: Heading
        additionalProperties: false
      - type: object
        title: quadrotor
        properties:
          v_x:
            type: number
            format: double
            description: Velocity along x
          v_y:
            type: number
            format: double
            description: Velocity along y
          v_z:
            type: number
            format: double
            description: Climb rate
        additionalProperties: false
      description: One value per state channel (SI units, rad for angles).
    Plant:
      anyOf:
      - type: object
        title: uav
        description: 'the paper''s 3-DOF point-mass UAV (eq. 25-26), Table 1''s constants: airspeed, flight-path angle, heading by thrust, load factor, bank angle'
        properties:
          rho:
            type: number
            format: double
            description: Air density rho (kg/m^3).
            default: 1.2251
          W:
            type: number
            format: double
            description: |-
              "Weight" W as printed in Table 1 (14,515, given in kg), substituted in eq. 25 where
              a force belongs: the reading under which the paper's gains work (docs/model.md,
              The units of W).
            default: 14515.0
          S:
            type: number
            format: double
            description: Reference area S (m^2).
            default: 37.16
          CD0:
            type: number
            format: double
            description: Parasite drag coefficient CD0.
            default: 0.02
          k:
            type: number
            format: double
            description: Induced drag coefficient k.
            default: 0.1
          g:
            type: number
            format: double
            description: Gravity g (m/s^2).
            default: 9.81
          T_max:
            type: number
            format: double
            description: Maximum thrust T_max (N).
            default: 113868.0
          n_max:
            type: number
            format: double
            description: Maximum load factor n_max.
            default: 7.0
          mu_max:
            type: number
            format: double
            description: Largest commanded bank angle mu_max (rad); not in Table 1 (160 deg by default).
            default: 2.792526803190927
          saturate:
            type: boolean
            description: |-
              Clamp commanded thrust to [0, T_max], load factor to [-n_max, n_max] and bank angle
              to [-mu_max, mu_max] at the actuator.
            default: false
          name:
            type: string
            description: The built-in plant (`GET /v1/plants`)
            enum:
            - uav
        additionalProperties: false
      - type: object
        title: quadrotor
        description: 'a quadrotor''s translational dynamics (the Crazyflie 2.0): velocity v_x, v_y, v_z by collective thrust, roll and pitch, yaw held, linear drag'
        required:
        - name
        properties:
          mass:
            type: number
            format: double
            description: Mass m (kg).
            default: 0.027
          g:
            type: number
            format: double
            description: Gravity g (m/s^2).
            default: 9.81
          k_xy:
            type: number
            format: double
            description: 'Linear drag coefficient in x and y (kg/s): drag force `-k_xy v`.'
            default: 0.0055658424
          k_z:
            type: number
            format: double
            description: Linear drag coefficient in z (kg/s).
            default: 0.0062525904
          T_max:
            type: number
            format: double
            description: Largest collective thrust T_max (N).
            default: 0.5959575
          tilt_max:
            type: number
            format: double
            description: Largest roll and pitch command (rad).
            default: 0.5235987755982988
          saturate:
            type: boolean
            description: |-
              Clamp the commanded thrust to [0, T_max] and the tilt commands to [-tilt_max,
              tilt_max] at the actuator.
            default: false
          name:
            type: string
            description: The built-in plant (`GET /v1/plants`)
            enum:
            - quadrotor
        additionalProperties: false
      - $ref: '#/components/schemas/EquationPlant'
      description: 'The plant: a built-in plant''s parameters with its `name`, the UAV''s parameters alone (no `name`: the UAV), or a plant of the class written as equations (a plant document: `states`, `actuators`, `f`; the engine flies three states and three actuators).'
    PlantDescription:
      type: object
      description: |-
        A built-in plant described: its channels and its parameters with their defaults (the plant
        written as equations is `ftc plants NAME --equations`).
      required:
      - name
      - description
      - states
      - actuators
      - parameters
      properties:
        name:
          type: string
          example: quadrotor
        description:
          type: string
        states:
          type: array
          items:
            $ref: '#/components/schemas/ChannelInfo'
          description: 'Its states (tracked and measured), in order: the keys of `initial`, `reference`, `noise`, ...'
        actuators:
          type: array
          items:
            $ref: '#/components/schemas/ChannelInfo'
          description: 'Its actuators, in order: the keys of `faults` and `actuator_faults`.'
        parameters:
          type: object
          description: 'Its parameters with their defaults: the rest of a scenario''s `plant`.'
    PlantInfo:
      type: object
      description: A built-in plant.
      required:
      - name
      - description
      properties:
        name:
          type: string
          description: Its name, as `plant.name` in a scenario document.
          example: quadrotor
        description:
          type: string
          description: What it is.
    PresetInfo:
      type: object
      description: A named scenario.
      required:
      - name
      - description
      properties:
        name:
          type: string
          description: Name to use as `preset` in a scenario document.
          example: paper
        description:
          type: string
          description: What the preset runs.
    Problem:
      type: object
      description: 'An RFC 9457 problem detail: what went wrong, and which field of the request caused it.'
      required:
      - type
      - title
      - status
      - detail
      properties:
        type:
          type: string
          description: URI reference naming the kind of problem (`urn:ftc:problem:...`, or `about:blank` for plain HTTP errors).
          example: urn:ftc:problem:invalid-scenario
        title:
          type: string
          description: Short summary of the kind of problem.
          example: Invalid scenario
        status:
          type: integer
          format: int32
          description: The HTTP status code.
          example: 422
          minimum: 0
        detail:
          type: string
          description: What exactly was wrong with this request.
          example: must be a finite number > 0; got -0.001
        field:
          type:
          - string
          - 'null'
          description: JSON Pointer (RFC 6901) to the offending field of the request body; empty for the whole document.
          example: /step
        limit:
          type:
          - integer
          - 'null'
          format: int64
          description: The limit the request exceeded, where one applies (bytes, state-steps, ...).
          minimum: 0
    Progress:
      type: object
      description: 'Finished cases (of a benchmark run: flights) out of all.'
      required:
      - done
      - total
      properties:
        done:
          type: integer
          minimum: 0
        total:
          type: integer
          minimum: 0
    ProgressEvent:
      type: object
      required:
      - event
      - data
      properties:
        event:
          type: string
          description: '`progress` while the campaign or benchmark run is queued or running, `end` with its final status (the last event)'
          enum:
          - progress
          - end
        data:
          type: string
          description: The job's summary (`CampaignSummary`, `BenchmarkSummary`) as JSON
    Quantity:
      oneOf:
      - type: number
        format: double
        description: A number, in the quantity's unit.
      - type: string
        description: An expression in the parameters (`"0.5 * rho * S"`).
      description: |-
        A number, or an expression (a string) in the parameters (and, for an actuator's trim,
        the states at their initial values).
    Ratios:
      type: object
      description: Baseline error divided by FTC error, per metric.
      required:
      - rms_error
      - max_abs_error
      properties:
        rms_error:
          $ref: '#/components/schemas/PerState_Option_f64'
          description: '`baseline / ftc` per state; null where the FTC error is zero.'
        max_abs_error:
          $ref: '#/components/schemas/PerState_Option_f64'
          description: '`baseline / ftc` per state; null where the FTC error is zero.'
    Readiness:
      type: object
      description: 'The service takes work: its job store answers.'
      required:
      - status
      properties:
        status:
          type: string
          example: ready
    Recovery:
      type: object
      description: |-
        How long the tracking took to return to the recovery band (|e| within 1 m/s, 0.05 deg
        and 0.1 deg on the three tracked states: `RECOVERY_BAND`) after a fault onset.
      required:
      - fault_at
      properties:
        fault_at:
          type: number
          format: double
          description: Last time every true LOE factor held its old value (s).
        recovered_at:
          type:
          - number
          - 'null'
          format: double
          description: |-
            First time after which |e| stayed within the band on every channel until the next
            onset or the end (s); null if it never did.
        time_to_recover:
          type:
          - number
          - 'null'
          format: double
          description: '`recovered_at - fault_at` (s).'
    Report:
      type: object
      description: The report of one suite run.
      required:
      - suite
      - commit
      - cores
      - reduced
      - case_names
      - designs
      properties:
        suite:
          type: string
          description: The suite's version (`ftc-benchmark/2`).
        commit:
          type: string
          description: The commit of the code that flew it (`git describe --always --dirty` at run time).
        cores:
          type: integer
          description: The cores of the machine.
          minimum: 0
        reduced:
          type: boolean
          description: Whether this is the reduced suite (the first flights of each case only).
        case_names:
          type: array
          items:
            type: string
          description: The cases in suite order.
        designs:
          type: object
          description: The scorecard of each design (or controller FMU), by name.
          additionalProperties:
            $ref: '#/components/schemas/DesignReport'
          propertyNames:
            type: string
    Scenario:
      type: object
      description: A complete, validated closed-loop scenario.
      required:
      - preset
      - controller
      - mode
      - duration
      - step
      - solver
      - rtol
      - atol
      - comm_step
      - output_interval
      - plant
      - initial
      - reference
      - faults
      - disturbance
      - gains
      properties:
        preset:
          type: string
          description: The preset the missing fields came from.
        controller:
          $ref: '#/components/schemas/ControllerKind'
          description: |-
            Which control law closes the loop: the reconfigurable controller (eq. 21) or the
            baseline without FTC (Section 4.1).
        mode:
          $ref: '#/components/schemas/Mode'
          description: The closed-loop semantics, continuous or sampled (`docs/model.md` section 7).
        duration:
          type: number
          format: double
          description: Simulated time (s).
        step:
          type: number
          format: double
          description: RK4 step (s); in sampled mode the largest internal sub-step of each unit; unused by the adaptive solvers.
        solver:
          $ref: '#/components/schemas/Solver'
          description: Integrator of the continuous mode.
        rtol:
          type: number
          format: double
          description: Relative error tolerance of the adaptive solvers (per step, per state component).
        atol:
          type: number
          format: double
          description: Absolute error tolerance of the adaptive solvers (state units).
        comm_step:
          type: number
          format: double
          description: 'Communication step of the sampled mode (s): at most `step` (one sub-step) or a whole multiple of it.'
        output_interval:
          type: number
          format: double
          description: Spacing of the output samples (s); metrics always use every step (time-weighted).
        plant:
          $ref: '#/components/schemas/Plant'
          description: |-
            The plant (docs/plants.md): the UAV's parameters, a built-in plant by name, or a
            plant written as equations.
        initial:
          $ref: '#/components/schemas/PerState_f64'
          description: Initial plant state x(0) (m/s, rad).
        reference:
          $ref: '#/components/schemas/PerState_Signal'
          description: 'The commands `r` the reference models follow (Section 4: m/s and rad).'
        faults:
          $ref: '#/components/schemas/PerActuator_Signal'
          description: 'One LOE factor signal per actuator (eq. 2): thrust, load factor, bank angle.'
        disturbance:
          $ref: '#/components/schemas/PerState_Signal'
          description: The additive disturbance `w` of eq. (1), per state (state units per s).
        gains:
          $ref: '#/components/schemas/Gains'
          description: |-
            Every gain of eq. (8)-(11), (19)-(21) and Remark 1 (the paper's values by default) and
            the design's limits (`docs/model.md` sections 3-5); `A`, `K`, `P` by their diagonals.
        noise:
          $ref: '#/components/schemas/Noise'
          description: Noise and bias on the measured state (none by default).
        actuator_faults:
          $ref: '#/components/schemas/PerActuator_ActuatorFault'
          description: Stuck actuators and actuator biases (docs/designs.md; none by default).
        sensor_faults:
          $ref: '#/components/schemas/PerState_SensorFault'
          description: Biases on what the controller measures (docs/designs.md; none by default).
      additionalProperties: false
    ScenarioDocument:
      type: object
      description: 'A scenario document: every field is optional; missing fields come from `preset`, the sections (plant, initial, reference, faults, disturbance, gains, noise, actuator_faults, sensor_faults) merge key by key, signals replace whole. `{}` is the paper''s scenario.'
      properties:
        preset:
          type: string
          description: The preset the missing fields come from (GET /v1/presets lists them).
          default: paper
          enum:
          - paper
          - paper-sampled
          - paper-sampled-bounded
          - nominal
          - robust
          - robust-governed
          - quadrotor
          - quadrotor-robust
        controller:
          $ref: '#/components/schemas/ControllerKind'
          description: |-
            Which control law closes the loop: the reconfigurable controller (eq. 21) or the
            baseline without FTC (Section 4.1).
        mode:
          $ref: '#/components/schemas/Mode'
          description: The closed-loop semantics, continuous or sampled (`docs/model.md` section 7).
        duration:
          type: number
          format: double
          description: Simulated time (s).
        step:
          type: number
          format: double
          description: RK4 step (s); in sampled mode the largest internal sub-step of each unit; unused by the adaptive solvers.
        solver:
          $ref: '#/components/schemas/Solver'
          description: Integrator of the continuous mode.
        rtol:
          type: number
          format: double
          description: Relative error tolerance of the adaptive solvers (per step, per state component).
        atol:
          type: number
          format: double
          description: Absolute error tolerance of the adaptive solvers (state units).
        comm_step:
          type: number
          format: double
          description: 'Communication step of the sampled mode (s): at most `step` (one sub-step) or a whole multiple of it.'
        output_interval:
          type: number
          format: double
          description: Spacing of the output samples (s); metrics always use every step (time-weighted).
        plant:
          $ref: '#/components/schemas/Plant'
          description: |-
            The plant (docs/plants.md): the UAV's parameters, a built-in plant by name, or a
            plant written as equations.
        initial:
          $ref: '#/components/schemas/PerState_f64Document'
        reference:
          $ref: '#/components/schemas/PerState_SignalDocument'
        faults:
          $ref: '#/components/schemas/PerActuator_SignalDocument'
        disturbance:
          $ref: '#/components/schemas/PerState_SignalDocument'
        gains:
          $ref: '#/components/schemas/Gains'
          description: |-
            Every gain of eq. (8)-(11), (19)-(21) and Remark 1 (the paper's values by default) and
            the design's limits (`docs/model.md` sections 3-5); `A`, `K`, `P` by their diagonals.
        noise:
          $ref: '#/components/schemas/Noise'
          description: Noise and bias on the measured state (none by default).
        actuator_faults:
          $ref: '#/components/schemas/PerActuator_ActuatorFaultDocument'
        sensor_faults:
          $ref: '#/components/schemas/PerState_SensorFaultDocument'
      additionalProperties: false
      examples:
      - {}
      - duration: 5
        output_interval: 0.05
      - controller: baseline
        output_interval: 0.1
      - duration: 10
        preset: paper-sampled-bounded
      - duration: 30
        faults:
          n:
            points:
            - - 0
              - 1
            - - 5
              - 1
            - - 5
              - 0.5
        gains:
          m_max: 0.3
        output_interval: 0.1
    SensorFault:
      type: object
      description: One measured channel's fault besides its noise.
      properties:
        bias:
          oneOf:
          - $ref: '#/components/schemas/Signal'
            description: |-
              Added to what the controller measures, in the state's unit (m/s, rad); a
              `points` signal gives a drift (null: none).
          - type: 'null'
          default: null
      additionalProperties: false
    Signal:
      oneOf:
      - type: object
        description: The same value at every time.
        required:
        - constant
        properties:
          constant:
            type: number
            format: double
            description: The same value at every time.
      - type: object
        description: |-
          Piecewise linear through `[t, value]` points, held flat outside them.
          A repeated `t` is a jump: exactly at `t` the first of its points holds.
        required:
        - points
        properties:
          points:
            type: array
            items:
              type: array
              items:
                type: number
                format: double
            description: |-
              Piecewise linear through `[t, value]` points, held flat outside them.
              A repeated `t` is a jump: exactly at `t` the first of its points holds.
      - type: object
        description: '`offset + amplitude * sin(omega * t + phase)`.'
        required:
        - sine
        properties:
          sine:
            $ref: '#/components/schemas/Sine'
            description: '`offset + amplitude * sin(omega * t + phase)`.'
      - type: object
        description: The sum of the listed signals.
        required:
        - sum
        properties:
          sum:
            type: array
            items:
              $ref: '#/components/schemas/Signal'
            description: The sum of the listed signals.
      description: A scalar function of time, as it appears in scenario JSON.
    SimResult:
      type: object
      description: The outcome of one closed-loop run.
      required:
      - status
      - diverged_at
      - message
      - time
      - signals
      - units
      - metrics
      - solver_stats
      properties:
        plant:
          type:
          - string
          - 'null'
          description: |-
            The plant flown (only in a result of another plant than the UAV: the UAV's results
            are what they always were); its channels name the signals and the metrics.
        status:
          $ref: '#/components/schemas/Status'
          description: Whether the run reached its end.
        diverged_at:
          type:
          - number
          - 'null'
          format: double
          description: Time at which the run stopped, when it diverged (s).
        message:
          type:
          - string
          - 'null'
          description: Why it diverged.
        time:
          type: array
          items:
            type: number
            format: double
          description: Sample times (s).
        signals:
          $ref: '#/components/schemas/Trajectories'
          description: |-
            Columnar trajectories: one array per signal of the run's plant, one value per sample
            (aligned with `time`).
        units:
          $ref: '#/components/schemas/Units'
          description: The unit of `time` and of every signal of the run's plant.
        metrics:
          $ref: '#/components/schemas/Metrics'
          description: The metrics of the run, over `e = x - x_m`.
        solver_stats:
          $ref: '#/components/schemas/SolverStats'
          description: 'Steps of the integration (sampled mode: the communication steps).'
    Sine:
      type: object
      description: 'Parameters of a sine signal (`{"sine": {...}}`).'
      required:
      - amplitude
      - omega
      properties:
        amplitude:
          type: number
          format: double
          description: Amplitude, in the signal's unit.
        omega:
          type: number
          format: double
          description: Angular frequency (rad/s).
        phase:
          type: number
          format: double
          description: Phase (rad; 0 by default).
        offset:
          type: number
          format: double
          description: Offset, in the signal's unit (0 by default).
      additionalProperties: false
    Solver:
      type: string
      description: The integrator of the continuous mode (`docs/reference.md`).
      enum:
      - rk4
      - dopri5
      - dop853
      - ros4
      - rodas3
      - hochost4
    SolverStats:
      type: object
      description: Step statistics of a run (`solver_stats` in the result).
      required:
      - accepted
      - rejected
      - max_consecutive_rejections
      - rhs_evaluations
      - min_step
      - max_step
      properties:
        accepted:
          type: integer
          format: int64
          description: 'Accepted steps (rk4: every step; sampled mode: communication steps).'
          minimum: 0
        rejected:
          type: integer
          format: int64
          description: Rejected steps (error estimate above tolerance, or a stage the closed loop could not evaluate).
          minimum: 0
        max_consecutive_rejections:
          type: integer
          format: int64
          description: Most rejections in a row before a step was accepted.
          minimum: 0
        rhs_evaluations:
          type: integer
          format: int64
          description: |-
            Evaluations of the closed-loop right-hand side, the Rosenbrock methods' differences
            for `df/dy` and `df/dt` included (sampled mode: RK4 stages of the plant unit's own
            right-hand side, four per sub-step of at most `step`, sub-steps ending on the
            breakpoints of its profiles).
          minimum: 0
        min_step:
          type: number
          format: double
          description: Smallest accepted step (s); a step cut short to land on a breakpoint or on the end counts.
        max_step:
          type: number
          format: double
          description: Largest accepted step (s).
        jacobian_evaluations:
          type: integer
          format: int64
          description: |-
            Jacobians `df/dy` evaluated (Rosenbrock methods: by forward differences, one per
            accepted step; the others take none).
          minimum: 0
        factorizations:
          type: integer
          format: int64
          description: 'LU factorizations of the iteration matrix (Rosenbrock methods: one per step tried).'
          minimum: 0
    StateBounds:
      anyOf:
      - type: object
        title: uav
        properties:
          V:
            type:
            - number
            - 'null'
            format: double
            description: Bound on the airspeed V (m/s).
          gamma:
            type:
            - number
            - 'null'
            format: double
            description: Bound on the flight-path angle gamma (rad).
          chi:
            type:
            - number
            - 'null'
            format: double
            description: Bound on the heading chi (rad).
        additionalProperties: false
      - type: object
        title: quadrotor
        properties:
          v_x:
            type:
            - number
            - 'null'
            format: double
            description: Velocity along x
          v_y:
            type:
            - number
            - 'null'
            format: double
            description: Velocity along y
          v_z:
            type:
            - number
            - 'null'
            format: double
            description: Climb rate
        additionalProperties: false
      description: Optional bounds per state channel (SI units, rad for angles).
    Status:
      type: string
      description: Whether the run reached its end.
      enum:
      - completed
      - diverged
    StoreHealth:
      type: object
      description: The state of the job store.
      required:
      - status
      - damaged
      properties:
        status:
          type: string
          description: |-
            `ok`; `unreachable` while its database does not answer (campaigns and benchmark runs
            are refused with 503 until it is back); `damaged` while some campaigns cannot be read
            back (delete them).
          example: ok
        error:
          type:
          - string
          - 'null'
          description: Why the database does not answer, while it does not.
        damaged:
          type: array
          items:
            type: string
          description: The campaigns found damaged since the start (each can be deleted with `DELETE /v1/campaigns/{id}`).
    Success:
      type: object
      description: A case succeeds when it completes (not diverged) and meets every bound given.
      properties:
        max_rms_error:
          $ref: '#/components/schemas/StateBounds'
          description: Bounds on the RMS of `e = x - x_m` over the run, per state.
        max_abs_error:
          $ref: '#/components/schemas/StateBounds'
          description: Bounds on `max |e|` over the run, per state.
        max_sigma_error:
          type:
          - number
          - 'null'
          format: double
          description: Bound on |sigma^ - sigma| at the end of the run, every actuator.
      additionalProperties: false
    Trajectories:
      anyOf:
      - type: object
        title: uav
        required:
        - V
        - gamma
        - chi
        - V_m
        - gamma_m
        - chi_m
        - r_V
        - r_gamma
        - r_chi
        - T
        - n
        - mu
        - sigma_T
        - sigma_n
        - sigma_mu
        - sigma_hat_T
        - sigma_hat_n
        - sigma_hat_mu
        - V_hat
        - gamma_hat
        - chi_hat
        - m
        - V_meas
        - gamma_meas
        - chi_meas
        - fault_T
        - fault_n
        - fault_mu
        - r_gov_V
        - r_gov_gamma
        - r_gov_chi
        properties:
          V:
            type: array
            items:
              type: number
              format: double
            description: airspeed V (m/s)
          gamma:
            type: array
            items:
              type: number
              format: double
            description: flight-path angle gamma (rad)
          chi:
            type: array
            items:
              type: number
              format: double
            description: heading angle chi (rad)
          V_m:
            type: array
            items:
              type: number
              format: double
            description: airspeed reference model output (m/s)
          gamma_m:
            type: array
            items:
              type: number
              format: double
            description: flight-path angle reference model output (rad)
          chi_m:
            type: array
            items:
              type: number
              format: double
            description: heading reference model output (rad)
          r_V:
            type: array
            items:
              type: number
              format: double
            description: airspeed reference input (m/s)
          r_gamma:
            type: array
            items:
              type: number
              format: double
            description: flight-path angle reference input (rad)
          r_chi:
            type: array
            items:
              type: number
              format: double
            description: heading reference input (rad)
          T:
            type: array
            items:
              type: number
              format: double
            description: commanded thrust (N)
          n:
            type: array
            items:
              type: number
              format: double
            description: commanded load factor (1)
          mu:
            type: array
            items:
              type: number
              format: double
            description: commanded bank angle (rad)
          sigma_T:
            type: array
            items:
              type: number
              format: double
            description: true LOE factor of the thrust (1)
          sigma_n:
            type: array
            items:
              type: number
              format: double
            description: true LOE factor of the load factor (1)
          sigma_mu:
            type: array
            items:
              type: number
              format: double
            description: true LOE factor of the bank angle (1)
          sigma_hat_T:
            type: array
            items:
              type: number
              format: double
            description: estimated LOE factor of the thrust (1)
          sigma_hat_n:
            type: array
            items:
              type: number
              format: double
            description: estimated LOE factor of the load factor (1)
          sigma_hat_mu:
            type: array
            items:
              type: number
              format: double
            description: estimated LOE factor of the bank angle (1)
          V_hat:
            type: array
            items:
              type: number
              format: double
            description: auxiliary system airspeed (m/s)
          gamma_hat:
            type: array
            items:
              type: number
              format: double
            description: auxiliary system flight-path angle (rad)
          chi_hat:
            type: array
            items:
              type: number
              format: double
            description: auxiliary system heading (rad)
          m:
            type: array
            items:
              type: number
              format: double
            description: adaptive sliding gain (1)
          V_meas:
            type: array
            items:
              type: number
              format: double
            description: airspeed as the controller measures it (with noise and bias) (m/s)
          gamma_meas:
            type: array
            items:
              type: number
              format: double
            description: flight-path angle as the controller measures it (rad)
          chi_meas:
            type: array
            items:
              type: number
              format: double
            description: heading as the controller measures it (rad)
          fault_T:
            type: array
            items:
              type: number
              format: double
            description: fault flag of the thrust (1 = detected, see gains.fdi) (1)
          fault_n:
            type: array
            items:
              type: number
              format: double
            description: fault flag of the load factor (1 = detected) (1)
          fault_mu:
            type: array
            items:
              type: number
              format: double
            description: fault flag of the bank angle (1 = detected) (1)
          r_gov_V:
            type: array
            items:
              type: number
              format: double
            description: governed airspeed command the reference model follows (r_V without gains.governor) (m/s)
          r_gov_gamma:
            type: array
            items:
              type: number
              format: double
            description: governed flight-path angle command (r_gamma without gains.governor) (rad)
          r_gov_chi:
            type: array
            items:
              type: number
              format: double
            description: governed heading command (r_chi without gains.governor) (rad)
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - v_x
        - v_y
        - v_z
        - v_x_m
        - v_y_m
        - v_z_m
        - r_v_x
        - r_v_y
        - r_v_z
        - T
        - phi
        - theta
        - sigma_T
        - sigma_phi
        - sigma_theta
        - sigma_hat_T
        - sigma_hat_phi
        - sigma_hat_theta
        - v_x_hat
        - v_y_hat
        - v_z_hat
        - m
        - v_x_meas
        - v_y_meas
        - v_z_meas
        - fault_T
        - fault_phi
        - fault_theta
        - r_gov_v_x
        - r_gov_v_y
        - r_gov_v_z
        properties:
          v_x:
            type: array
            items:
              type: number
              format: double
            description: velocity along x (m/s)
          v_y:
            type: array
            items:
              type: number
              format: double
            description: velocity along y (m/s)
          v_z:
            type: array
            items:
              type: number
              format: double
            description: climb rate (m/s)
          v_x_m:
            type: array
            items:
              type: number
              format: double
            description: velocity along x reference model output (m/s)
          v_y_m:
            type: array
            items:
              type: number
              format: double
            description: velocity along y reference model output (m/s)
          v_z_m:
            type: array
            items:
              type: number
              format: double
            description: climb rate reference model output (m/s)
          r_v_x:
            type: array
            items:
              type: number
              format: double
            description: velocity along x reference input (m/s)
          r_v_y:
            type: array
            items:
              type: number
              format: double
            description: velocity along y reference input (m/s)
          r_v_z:
            type: array
            items:
              type: number
              format: double
            description: climb rate reference input (m/s)
          T:
            type: array
            items:
              type: number
              format: double
            description: commanded collective thrust (N)
          phi:
            type: array
            items:
              type: number
              format: double
            description: commanded roll command (rad)
          theta:
            type: array
            items:
              type: number
              format: double
            description: commanded pitch command (rad)
          sigma_T:
            type: array
            items:
              type: number
              format: double
            description: true LOE factor of the collective thrust (1)
          sigma_phi:
            type: array
            items:
              type: number
              format: double
            description: true LOE factor of the roll command (1)
          sigma_theta:
            type: array
            items:
              type: number
              format: double
            description: true LOE factor of the pitch command (1)
          sigma_hat_T:
            type: array
            items:
              type: number
              format: double
            description: estimated LOE factor of the collective thrust (1)
          sigma_hat_phi:
            type: array
            items:
              type: number
              format: double
            description: estimated LOE factor of the roll command (1)
          sigma_hat_theta:
            type: array
            items:
              type: number
              format: double
            description: estimated LOE factor of the pitch command (1)
          v_x_hat:
            type: array
            items:
              type: number
              format: double
            description: auxiliary system velocity along x (m/s)
          v_y_hat:
            type: array
            items:
              type: number
              format: double
            description: auxiliary system velocity along y (m/s)
          v_z_hat:
            type: array
            items:
              type: number
              format: double
            description: auxiliary system climb rate (m/s)
          m:
            type: array
            items:
              type: number
              format: double
            description: adaptive sliding gain (1)
          v_x_meas:
            type: array
            items:
              type: number
              format: double
            description: velocity along x as the controller measures it (m/s)
          v_y_meas:
            type: array
            items:
              type: number
              format: double
            description: velocity along y as the controller measures it (m/s)
          v_z_meas:
            type: array
            items:
              type: number
              format: double
            description: climb rate as the controller measures it (m/s)
          fault_T:
            type: array
            items:
              type: number
              format: double
            description: fault flag of the collective thrust (1 = detected) (1)
          fault_phi:
            type: array
            items:
              type: number
              format: double
            description: fault flag of the roll command (1 = detected) (1)
          fault_theta:
            type: array
            items:
              type: number
              format: double
            description: fault flag of the pitch command (1 = detected) (1)
          r_gov_v_x:
            type: array
            items:
              type: number
              format: double
            description: governed velocity along x command (m/s)
          r_gov_v_y:
            type: array
            items:
              type: number
              format: double
            description: governed velocity along y command (m/s)
          r_gov_v_z:
            type: array
            items:
              type: number
              format: double
            description: governed climb rate command (m/s)
        additionalProperties: false
      description: 'Columnar trajectories: one array per signal of the run''s plant, one value per sample (aligned with `time`).'
    Units:
      anyOf:
      - type: object
        title: uav
        required:
        - time
        - V
        - gamma
        - chi
        - V_m
        - gamma_m
        - chi_m
        - r_V
        - r_gamma
        - r_chi
        - T
        - n
        - mu
        - sigma_T
        - sigma_n
        - sigma_mu
        - sigma_hat_T
        - sigma_hat_n
        - sigma_hat_mu
        - V_hat
        - gamma_hat
        - chi_hat
        - m
        - V_meas
        - gamma_meas
        - chi_meas
        - fault_T
        - fault_n
        - fault_mu
        - r_gov_V
        - r_gov_gamma
        - r_gov_chi
        properties:
          time:
            type: string
            enum:
            - s
          V:
            type: string
            enum:
            - m/s
          gamma:
            type: string
            enum:
            - rad
          chi:
            type: string
            enum:
            - rad
          V_m:
            type: string
            enum:
            - m/s
          gamma_m:
            type: string
            enum:
            - rad
          chi_m:
            type: string
            enum:
            - rad
          r_V:
            type: string
            enum:
            - m/s
          r_gamma:
            type: string
            enum:
            - rad
          r_chi:
            type: string
            enum:
            - rad
          T:
            type: string
            enum:
            - N
          n:
            type: string
            enum:
            - '1'
          mu:
            type: string
            enum:
            - rad
          sigma_T:
            type: string
            enum:
            - '1'
          sigma_n:
            type: string
            enum:
            - '1'
          sigma_mu:
            type: string
            enum:
            - '1'
          sigma_hat_T:
            type: string
            enum:
            - '1'
          sigma_hat_n:
            type: string
            enum:
            - '1'
          sigma_hat_mu:
            type: string
            enum:
            - '1'
          V_hat:
            type: string
            enum:
            - m/s
          gamma_hat:
            type: string
            enum:
            - rad
          chi_hat:
            type: string
            enum:
            - rad
          m:
            type: string
            enum:
            - '1'
          V_meas:
            type: string
            enum:
            - m/s
          gamma_meas:
            type: string
            enum:
            - rad
          chi_meas:
            type: string
            enum:
            - rad
          fault_T:
            type: string
            enum:
            - '1'
          fault_n:
            type: string
            enum:
            - '1'
          fault_mu:
            type: string
            enum:
            - '1'
          r_gov_V:
            type: string
            enum:
            - m/s
          r_gov_gamma:
            type: string
            enum:
            - rad
          r_gov_chi:
            type: string
            enum:
            - rad
        additionalProperties: false
      - type: object
        title: quadrotor
        required:
        - time
        - v_x
        - v_y
        - v_z
        - v_x_m
        - v_y_m
        - v_z_m
        - r_v_x
        - r_v_y
        - r_v_z
        - T
        - phi
        - theta
        - sigma_T
        - sigma_phi
        - sigma_theta
        - sigma_hat_T
        - sigma_hat_phi
        - sigma_hat_theta
        - v_x_hat
        - v_y_hat
        - v_z_hat
        - m
        - v_x_meas
        - v_y_meas
        - v_z_meas
        - fault_T
        - fault_phi
        - fault_theta
        - r_gov_v_x
        - r_gov_v_y
        - r_gov_v_z
        properties:
          time:
            type: string
            enum:
            - s
          v_x:
            type: string
            enum:
            - m/s
          v_y:
            type: string
            enum:
            - m/s
          v_z:
            type: string
            enum:
            - m/s
          v_x_m:
            type: string
            enum:
            - m/s
          v_y_m:
            type: string
            enum:
            - m/s
          v_z_m:
            type: string
            enum:
            - m/s
          r_v_x:
            type: string
            enum:
            - m/s
          r_v_y:
            type: string
            enum:
            - m/s
          r_v_z:
            type: string
            enum:
            - m/s
          T:
            type: string
            enum:
            - N
          phi:
            type: string
            enum:
            - rad
          theta:
            type: string
            enum:
            - rad
          sigma_T:
            type: string
            enum:
            - '1'
          sigma_phi:
            type: string
            enum:
            - '1'
          sigma_theta:
            type: string
            enum:
            - '1'
          sigma_hat_T:
            type: string
            enum:
            - '1'
          sigma_hat_phi:
            type: string
            enum:
            - '1'
          sigma_hat_theta:
            type: string
            enum:
            - '1'
          v_x_hat:
            type: string
            enum:
            - m/s
          v_y_hat:
            type: string
            enum:
            - m/s
          v_z_hat:
            type: string
            enum:
            - m/s
          m:
            type: string
            enum:
            - '1'
          v_x_meas:
            type: string
            enum:
            - m/s
          v_y_meas:
            type: string
            enum:
            - m/s
          v_z_meas:
            type: string
            enum:
            - m/s
          fault_T:
            type: string
            enum:
            - '1'
          fault_phi:
            type: string
            enum:
            - '1'
          fault_theta:
            type: string
            enum:
            - '1'
          r_gov_v_x:
            type: string
            enum:
            - m/s
          r_gov_v_y:
            type: string
            enum:
            - m/s
          r_gov_v_z:
            type: string
            enum:
            - m/s
        additionalProperties: false
      description: The unit of `time` and of every signal of the run's plant.
    Variation:
      type: object
      description: |-
        One varied parameter: a JSON Pointer into the complete scenario (or several that
        take the same value, e.g. both times of a jump) and exactly one of `values` (a
        grid), `uniform` `[lo, hi]` or `normal` `{mean, sd}`.
      required:
      - path
      properties:
        path:
          $ref: '#/components/schemas/Paths'
          description: RFC 6901 pointer(s), e.g. `/gains/zeta` or `["/faults/n/points/1/0", "/faults/n/points/2/0"]`.
        values:
          type:
          - array
          - 'null'
          items: {}
          description: 'A grid: every case takes each of these values in turn.'
        uniform:
          type:
          - array
          - 'null'
          items:
            type: number
            format: double
          description: A seeded uniform draw in `[lo, hi]`.
        normal:
          oneOf:
          - $ref: '#/components/schemas/Normal'
            description: A seeded normal draw.
          - type: 'null'
      additionalProperties: false
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: The token of `--api-token` / `FTC_API_TOKEN`. Without one configured the service asks for none; with one, the operations that create, cancel or resume campaigns need it (and every `/v1` read but health with `--api-token-reads`); a missing or wrong token gets 401 problem+json.
tags:
- name: service
  description: Health of the service
- name: presets
  description: Named scenarios to start from
- name: simulations
  description: Closed-loop runs
- name: fmus
  description: The FMUs, FMI 2.0 and FMI 3.0, each with Model Exchange and Co-Simulation
- name: campaigns
  description: 'Fault campaigns: many seeded variations of a scenario, run as durable jobs'
- name: benchmarks
  description: The benchmark suite's scorecard of our designs, run as durable jobs
- name: figures
  description: SVG figures in the paper's layout
