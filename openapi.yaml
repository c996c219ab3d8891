openapi: 3.1.0
info:
  title: ftc-api
  description: Runs the closed-loop scenarios of Zhou & Xu (2015), robust fault-tolerant control of a non-affine UAV, and returns trajectories and metrics. Angles are in radians, all quantities SI.
  license:
    name: MIT OR Apache-2.0
    identifier: MIT OR Apache-2.0
  version: 0.1.0
paths:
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
      summary: Downloads an FMU (`FtcController` or `UavPlant`) when it has been built.
      operationId: downloadFmu
      parameters:
      - name: name
        in: path
        description: 'Model name: `FtcController` or `UavPlant`'
        required: true
        schema:
          type: string
        example: FtcController
      responses:
        '200':
          description: The FMU (a zip archive)
          content:
            application/octet-stream: {}
        '404':
          description: No such thing; `detail` says what exists or how to build it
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
  /v1/simulations:
    post:
      tags:
      - simulations
      summary: 'Runs one scenario and returns its result: JSON by default, CSV for `Accept: text/csv`.'
      description: |-
        Results hold one sample per `output_interval` (default: every step, 60,001 samples for
        the paper); enlarge `output_interval` to get less. Metrics always use every step.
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
        '400':
          description: The body is not JSON; `field` is where the parser stopped
          content:
            application/problem+json:
              schema:
                $ref: '#/components/schemas/Problem'
        '406':
          description: Neither JSON nor CSV is acceptable to the client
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
    ErrorRatios:
      type: object
      description: '`baseline / ftc` per state; null where the FTC error is zero.'
      properties:
        V:
          type:
          - number
          - 'null'
          format: double
        gamma:
          type:
          - number
          - 'null'
          format: double
        chi:
          type:
          - number
          - 'null'
          format: double
    FaultSignals:
      type: object
      description: 'One LOE factor signal per actuator (eq. 2): thrust, load factor, bank angle.'
      required:
      - T
      - n
      - mu
      properties:
        T:
          $ref: '#/components/schemas/Signal'
        n:
          $ref: '#/components/schemas/Signal'
        mu:
          $ref: '#/components/schemas/Signal'
      additionalProperties: false
    FaultSignalsDocument:
      type: object
      description: 'One LOE factor signal per actuator (eq. 2): thrust, load factor, bank angle.'
      properties:
        T:
          $ref: '#/components/schemas/Signal'
        n:
          $ref: '#/components/schemas/Signal'
        mu:
          $ref: '#/components/schemas/Signal'
      additionalProperties: false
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
      properties:
        status:
          type: string
          description: Always `ok` when the service answers.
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
          description: Simulations running or waiting right now.
          minimum: 0
    Initial:
      type: object
      description: Initial plant state.
      required:
      - V
      - gamma
      - chi
      properties:
        V:
          type: number
          format: double
          description: Airspeed V(0) (m/s).
        gamma:
          type: number
          format: double
          description: Flight-path angle gamma(0) (rad).
        chi:
          type: number
          format: double
          description: Heading chi(0) (rad).
      additionalProperties: false
    InitialDocument:
      type: object
      description: Initial plant state.
      properties:
        V:
          type: number
          format: double
          description: Airspeed V(0) (m/s).
        gamma:
          type: number
          format: double
          description: Flight-path angle gamma(0) (rad).
        chi:
          type: number
          format: double
          description: Heading chi(0) (rad).
      additionalProperties: false
    Metrics:
      type: object
      description: The metrics of a run, over e = x - x_m.
      required:
      - rms_error
      - max_abs_error
      - iae
      - sigma_hat_final
      - sigma_convergence
      properties:
        rms_error:
          $ref: '#/components/schemas/PerState'
        max_abs_error:
          $ref: '#/components/schemas/PerState'
        iae:
          $ref: '#/components/schemas/PerState'
          description: Integral of |e| over time (trapezoidal).
        sigma_hat_final:
          $ref: '#/components/schemas/PerActuator_f64'
        sigma_convergence:
          $ref: '#/components/schemas/PerActuator_Vec_Convergence'
          description: Convergence of sigma^ after each change of the true sigma (tolerance 0.02).
    Mode:
      type: string
      description: The closed-loop semantics (SPEC section 7).
      enum:
      - continuous
      - sampled
    PerActuator_Vec_Convergence:
      type: object
      description: One value per actuator.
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
    PerActuator_f64:
      type: object
      description: One value per actuator.
      required:
      - T
      - n
      - mu
      properties:
        T:
          type: number
          format: double
        n:
          type: number
          format: double
        mu:
          type: number
          format: double
    PerState:
      type: object
      description: One value per state channel (SI units, rad for angles).
      required:
      - V
      - gamma
      - chi
      properties:
        V:
          type: number
          format: double
        gamma:
          type: number
          format: double
        chi:
          type: number
          format: double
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
    Ratios:
      type: object
      description: Baseline error divided by FTC error, per metric.
      required:
      - rms_error
      - max_abs_error
      properties:
        rms_error:
          $ref: '#/components/schemas/ErrorRatios'
        max_abs_error:
          $ref: '#/components/schemas/ErrorRatios'
    Scenario:
      type: object
      description: A complete, validated closed-loop scenario.
      required:
      - preset
      - controller
      - mode
      - duration
      - step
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
        mode:
          $ref: '#/components/schemas/Mode'
        duration:
          type: number
          format: double
          description: Simulated time (s).
        step:
          type: number
          format: double
          description: RK4 step (s); in sampled mode the largest internal sub-step of each unit.
        comm_step:
          type: number
          format: double
          description: 'Communication step of the sampled mode (s): at most `step` (one sub-step) or a whole multiple of it.'
        output_interval:
          type: number
          format: double
          description: Spacing of the output samples (s); metrics always use every step.
        plant:
          $ref: '#/components/schemas/UavParams'
        initial:
          $ref: '#/components/schemas/Initial'
        reference:
          $ref: '#/components/schemas/StateSignals'
        faults:
          $ref: '#/components/schemas/FaultSignals'
        disturbance:
          $ref: '#/components/schemas/StateSignals'
        gains:
          $ref: '#/components/schemas/Gains'
      additionalProperties: false
    ScenarioDocument:
      type: object
      description: 'A scenario document: every field is optional; missing fields come from `preset`, the sections (plant, initial, reference, faults, disturbance, gains) merge key by key, signals replace whole. `{}` is the paper''s scenario.'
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
        controller:
          $ref: '#/components/schemas/ControllerKind'
        mode:
          $ref: '#/components/schemas/Mode'
        duration:
          type: number
          format: double
          description: Simulated time (s).
        step:
          type: number
          format: double
          description: RK4 step (s); in sampled mode the largest internal sub-step of each unit.
        comm_step:
          type: number
          format: double
          description: 'Communication step of the sampled mode (s): at most `step` (one sub-step) or a whole multiple of it.'
        output_interval:
          type: number
          format: double
          description: Spacing of the output samples (s); metrics always use every step.
        plant:
          $ref: '#/components/schemas/UavParams'
        initial:
          $ref: '#/components/schemas/InitialDocument'
        reference:
          $ref: '#/components/schemas/StateSignalsDocument'
        faults:
          $ref: '#/components/schemas/FaultSignalsDocument'
        disturbance:
          $ref: '#/components/schemas/StateSignalsDocument'
        gains:
          $ref: '#/components/schemas/Gains'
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
      properties:
        status:
          $ref: '#/components/schemas/Status'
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
        units:
          $ref: '#/components/schemas/Units'
        metrics:
          $ref: '#/components/schemas/Metrics'
    Sine:
      type: object
      description: Parameters of a [`Signal::Sine`].
      required:
      - amplitude
      - omega
      properties:
        amplitude:
          type: number
          format: double
        omega:
          type: number
          format: double
          description: Angular frequency (rad/s).
        phase:
          type: number
          format: double
        offset:
          type: number
          format: double
      additionalProperties: false
    StateSignals:
      type: object
      description: One signal per state channel (references in m/s and rad, disturbances in state units per s).
      required:
      - V
      - gamma
      - chi
      properties:
        V:
          $ref: '#/components/schemas/Signal'
        gamma:
          $ref: '#/components/schemas/Signal'
        chi:
          $ref: '#/components/schemas/Signal'
      additionalProperties: false
    StateSignalsDocument:
      type: object
      description: One signal per state channel (references in m/s and rad, disturbances in state units per s).
      properties:
        V:
          $ref: '#/components/schemas/Signal'
        gamma:
          $ref: '#/components/schemas/Signal'
        chi:
          $ref: '#/components/schemas/Signal'
      additionalProperties: false
    Status:
      type: string
      description: Whether the run reached its end.
      enum:
      - completed
      - diverged
    Trajectories:
      type: object
      description: 'Columnar trajectories: one array per signal, one value per sample (aligned with `time`).'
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
      additionalProperties: false
    UavParams:
      type: object
      description: |-
        Table 1 of the paper plus gravity and actuator saturation.

        **Units of `W`.** Table 1 calls `W` a weight but gives kilograms; the default
        substitutes `W = 14515` into the constants exactly as printed, which is the
        reading under which the paper's gains work. With `W` as a force
        (`14515 * 9.81` N) the FTC loop reaches a singular `dF/du` (see README).
      properties:
        rho:
          type: number
          format: double
          description: Air density rho (kg/m^3).
          default: 1.2251
        W:
          type: number
          format: double
          description: '"Weight" W as printed in Table 1 (see the note on its units).'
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
        saturate:
          type: boolean
          description: Clamp commanded thrust to [0, T_max] and load factor to [-n_max, n_max] at the actuator.
          default: false
      additionalProperties: false
    Units:
      type: object
      description: The unit of `time` and of every signal.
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
      additionalProperties: false
tags:
- name: service
  description: Health of the service
- name: presets
  description: Named scenarios to start from
- name: simulations
  description: Closed-loop runs
- name: fmus
  description: The FMI 2.0 co-simulation units
