openapi: 3.1.0
info:
  title: meshdenoise
  version: 0.1.0
  summary: Feature-preserving mesh denoising as a job service.
  description: |
    Upload a triangle mesh (glTF 2.0 .glb/.gltf, Draco .drc, or OFF/PLY/OBJ), get it back denoised
    with the normal-tensor method of Tsuchie & Higashi (2012), with per-vertex saliency
    attributes `_SALIENCY`, `_FEATURE_CLASS` and `_PRINCIPAL_DIR`.

    Errors are RFC 9457 problem documents (`application/problem+json`). When the server runs with
    an API key, every route but `/healthz`, `/readyz`, `/metrics` and the page (`/`, `/ui/`) requires it, as
    `Authorization: Bearer KEY` or `X-API-Key: KEY`; a request to an unknown path without the key
    gets 401, not 404.

    Any route may also answer, before routing, with a problem and `Connection: close`: 400 for a
    request head or body framing that breaks RFC 9112 (Content-Length with Transfer-Encoding,
    differing or non-digit Content-Lengths, a Transfer-Encoding other than `chunked`, a bad chunk
    size, HTTP/1.1 without Host, bare LF or control bytes in the head), 408 for a head not
    received within the header timeout, 414 for a request line over 8 KiB, 415 for a
    Content-Encoding other than identity, gzip or deflate, 431 for a header line over 8 KiB, more
    than 100 headers or 64 KiB of head, 501 for an unknown method, 505 for HTTP other than 1.0/1.1,
    and 503 with `Retry-After` past the connection limits (in all, and per client address) or
    when every thread for long requests (uploads, downloads, event streams) is busy. A parameter
    given twice, or several `file` parts, is 400.
  license:
    name: Proprietary
servers:
  - url: http://127.0.0.1:8080
security:
  - {}
  - bearer: []
  - apiKey: []
paths:
  /v1/jobs:
    get:
      operationId: listJobs
      summary: The most recent jobs (of the whole cluster), newest first, a page at a time.
      description: |
        Jobs are kept for the retention time (or until deleted). A job keeps its place between
        pages: jobs submitted after the first page was read do not shift the later ones. Any
        other query parameter is refused with 400.
      parameters:
        - name: page_size
          in: query
          description: Jobs per page.
          schema: {type: integer, minimum: 1, maximum: 100, default: 20}
        - name: page_token
          in: query
          description: The `next_page_token` of the page before; opaque.
          schema: {type: string}
      responses:
        '200':
          description: One page of jobs.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/JobList'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Busy'}
    post:
      operationId: submitJob
      summary: Upload a mesh and queue a denoising job.
      description: |
        The body is the mesh itself (its Content-Type names the format, or `?format=`), or
        `multipart/form-data` with a `file` part and optional parameter fields. The body limit
        applies after decompression and to chunked bodies too. Here only the size, the content
        type, the parameters and the first bytes are checked; the worker reads the mesh, so a
        file that starts right but is malformed is accepted and its job fails with the problem
        (`state: failed`, `error` with 400, 413, 415 or 422). POST /v1/denoise answers with that
        problem directly.
      parameters:
        - $ref: '#/components/parameters/format'
        - $ref: '#/components/parameters/method'
        - $ref: '#/components/parameters/MethodParameters'
        - $ref: '#/components/parameters/output'
        - $ref: '#/components/parameters/draco'
        - name: Idempotency-Key
          in: header
          description: >-
            Makes a retried submission safe: the same key with the same request (body, format and
            parameters) answers 200 with the job the first one made, for as long as that job is kept
            (the retention time, or until it is deleted); the same key with a different request is
            refused with 422. A key is unique across a cluster of replicas sharing one database:
            retries sent to different replicas get the same job. 1 to 255 visible ASCII characters
            (else 400).
          schema: {type: string, minLength: 1, maxLength: 255, pattern: '^[!-~]+$'}
      requestBody:
        $ref: '#/components/requestBodies/Mesh'
      responses:
        '200':
          description: A retry with the Idempotency-Key of an earlier submission; its job.
          headers:
            Location:
              description: The job resource.
              schema: {type: string}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '202':
          description: Accepted and queued.
          headers:
            Location:
              description: The job resource.
              schema: {type: string, examples: ['/v1/jobs/3f2a0c9e8b7d41c6a5e4f3b2a1c0d9e8']}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Busy'}
        '507': {$ref: '#/components/responses/Problem'}
  /v1/jobs/{id}:
    parameters:
      - $ref: '#/components/parameters/id'
    get:
      operationId: getJob
      summary: State, progress, parameters and, when done, statistics and the result link.
      responses:
        '200':
          description: The job.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
    delete:
      operationId: deleteJob
      summary: Cancel a queued or running job, or delete a finished one and its files.
      responses:
        '202':
          description: Cancellation requested; a running job stops, on whichever replica runs it, within a quarter of a second and the iteration under way.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Job'}
        '204': {description: Deleted.}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
  /v1/jobs/{id}/events:
    parameters:
      - $ref: '#/components/parameters/id'
    get:
      operationId: jobEvents
      summary: Server-Sent Events with the job resource on every change, until a terminal state.
      description: |
        Each event is `event: progress` (or the terminal state's name: `succeeded`, `failed`,
        `cancelled`), `id:` a change counter, and `data:` the Job JSON; at most ten events a
        second, each with the job as it is when sent. The stream ends after the terminal event,
        or with `event: shutdown` (the Job JSON as it stands) when the server shuts down; the
        job itself is not lost (reconnect, or poll), or with `event: deleted` (the job as last
        seen) when the job is deleted meanwhile. Any replica of a cluster follows a job that
        another one runs. A comment line is sent every 15 s of silence.
      responses:
        '200':
          description: The event stream.
          content:
            text/event-stream:
              schema: {type: string}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Busy'}
  /v1/jobs/{id}/result:
    parameters:
      - $ref: '#/components/parameters/id'
    get:
      operationId: jobResult
      summary: The denoised mesh.
      responses:
        '200':
          description: The mesh, with a Content-Disposition file name.
          headers:
            Content-Disposition:
              schema: {type: string}
          content:
            model/gltf-binary: {schema: {type: string, contentMediaType: model/gltf-binary}}
            model/gltf+json: {schema: {type: string}}
            application/x-draco: {schema: {type: string, contentMediaType: application/x-draco}}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
  /v1/jobs/{id}/preview.png:
    parameters:
      - $ref: '#/components/parameters/id'
    get:
      operationId: jobPreview
      summary: A picture of the result, drawn on the server (for reports and thumbnails).
      description: |
        The result's parts from one camera (looking down from front-right-above at the whole
        mesh, orthographic), flat-shaded on a light grey background, coloured by the feature
        classes the result carries (surface grey, crease orange, corner blue, none dark), by its
        saliency triples (those three colours mixed in proportion) or plain. Drawn once per
        colour and size and kept while the job is (least recently used pictures first out).
      parameters:
        - name: color
          in: query
          schema: {type: string, enum: [class, saliency, plain], default: class}
        - name: size
          in: query
          description: The square picture's side.
          schema: {type: integer, minimum: 16, maximum: 1024, default: 256}
      responses:
        '200':
          description: The picture.
          content:
            image/png: {schema: {type: string, contentMediaType: image/png}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Busy'}
  /v1/denoise:
    post:
      operationId: denoiseSync
      summary: Synchronous form for small meshes; answers the denoised mesh.
      parameters:
        - $ref: '#/components/parameters/format'
        - $ref: '#/components/parameters/method'
        - $ref: '#/components/parameters/MethodParameters'
        - $ref: '#/components/parameters/output'
        - $ref: '#/components/parameters/draco'
      requestBody:
        $ref: '#/components/requestBodies/Mesh'
      responses:
        '200':
          description: The denoised mesh.
          content:
            model/gltf-binary: {schema: {type: string, contentMediaType: model/gltf-binary}}
            model/gltf+json: {schema: {type: string}}
            application/x-draco: {schema: {type: string, contentMediaType: application/x-draco}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Busy'}
  /v1/info:
    get:
      operationId: info
      summary: Version, limits, methods and parameters with their defaults and ranges.
      responses:
        '200':
          description: Service description.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Info'}
        '401': {$ref: '#/components/responses/Problem'}
  /:
    get:
      operationId: page
      summary: The browser page (HTML). Needs no key; it sends the key the user types with each API request.
      security: [{}]
      responses:
        '200':
          description: The page, with an ETag (revalidated on every load).
          content:
            text/html: {schema: {type: string}}
        '304': {description: Unchanged (If-None-Match).}
  /ui/{file}:
    get:
      operationId: pageFile
      summary: The page's scripts and styles and the three.js files it imports, embedded in the server at build time.
      security: [{}]
      parameters:
        - name: file
          in: path
          required: true
          schema: {type: string, pattern: '^[A-Za-z0-9_./-]+$', examples: [app.js, three/build/three.module.js]}
      responses:
        '200':
          description: The file, with an ETag (revalidated on every load).
          content:
            text/javascript: {schema: {type: string}}
            text/css: {schema: {type: string}}
            application/wasm: {schema: {type: string}}
        '304': {description: Unchanged (If-None-Match).}
        '404': {$ref: '#/components/responses/Problem'}
  /healthz:
    get:
      operationId: healthz
      summary: Liveness.
      security: [{}]
      responses:
        '200':
          description: Alive.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Health'}
  /readyz:
    get:
      operationId: readyz
      summary: Readiness; 503 while draining, with a full queue (the cluster's), or while the job store cannot be written or reached.
      security: [{}]
      responses:
        '200':
          description: Ready.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Health'}
        '503':
          description: Not ready.
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Health'}
  /metrics:
    get:
      operationId: metrics
      summary: Prometheus text format 0.0.4.
      security: [{}]
      responses:
        '200':
          description: Metrics.
          content:
            text/plain:
              schema: {type: string}
components:
  securitySchemes:
    bearer: {type: http, scheme: bearer}
    apiKey: {type: apiKey, in: header, name: X-API-Key}
  parameters:
    id:
      name: id
      in: path
      required: true
      schema: {type: string, pattern: '^[0-9a-f]{32}$'}
    format:
      name: format
      in: query
      description: Format of the upload when its Content-Type does not say.
      schema: {$ref: 'tables.schema.json#/$defs/InputFormat'}
    MethodParameters:
      name: parameters
      in: query
      style: form
      explode: true
      description: >-
        The parameters of the chosen method, each a query (or form) field of its own name, such as
        crease_angle, iterations, tensor_iterations for ntf or lambda and mu for taubin. A field the
        method does not have is refused (422). proto/tables.schema.json, generated from the method
        table, has each method's parameters with defaults and ranges; GET /v1/info serves the same.
      schema: {$ref: 'tables.schema.json#/$defs/QueryParameters'}
    output:
      name: output
      in: query
      description: Output format; default the input's (glb for OFF/PLY/OBJ).
      schema: {$ref: 'tables.schema.json#/$defs/OutputFormat'}
    draco:
      name: draco
      in: query
      description: Compress glTF output with KHR_draco_mesh_compression.
      schema: {type: boolean, default: false}
    method:
      name: method
      in: query
      description: >-
        Denoising method. adaptive (the default) measures its scales on the mesh and scores best on the
        dev corpus and first or within 2 % of the first in every robustness family (README, "The
        adaptive method");
        ntf is the paper's normal-tensor method, reproducing ALGORITHM.md; the others are the comparison
        methods. GET /v1/info lists each with its parameters.
      schema: {$ref: 'tables.schema.json#/$defs/MethodName'}
  requestBodies:
    Mesh:
      required: true
      content:
        model/gltf-binary: {schema: {type: string, contentMediaType: model/gltf-binary}}
        model/gltf+json: {schema: {type: string}}
        application/x-draco: {schema: {type: string, contentMediaType: application/x-draco}}
        application/octet-stream: {schema: {type: string}}
        model/x-off: {schema: {type: string}}
        model/x-ply: {schema: {type: string}}
        model/obj: {schema: {type: string}}
        multipart/form-data:
          schema:
            type: object
            required: [file]
            allOf: [{$ref: 'tables.schema.json#/$defs/QueryParameters'}]
            properties:
              file: {type: string, contentMediaType: application/octet-stream}
              output: {type: string}
              draco: {type: boolean}
              method: {type: string}
              format: {type: string}
  responses:
    Problem:
      description: A problem document.
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Busy:
      description: >-
        The queue (of the cluster) is full, the server is draining, or its database cannot be
        reached; retry after the given seconds.
      headers:
        Retry-After:
          schema: {type: integer}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
  schemas:
    Problem:
      type: object
      description: RFC 9457 problem details.
      required: [type, title, status, detail]
      properties:
        type: {type: string}
        title: {type: string}
        status: {type: integer, minimum: 100, maximum: 599}
        detail: {type: string, minLength: 1}
        instance: {type: string}
      examples:
        - {type: about:blank, title: Unprocessable content, status: 422, detail: 'parameter iterations must be an integer in [0, 1000], got 5000'}
    JobParameters:
      description: The job's method with the value of every one of its parameters, and the output.
      type: object
      required: [method, output, draco]
      properties:
        output: {$ref: 'tables.schema.json#/$defs/OutputFormat'}
        draco: {type: boolean}
      $ref: 'tables.schema.json#/$defs/MethodParameters'
      unevaluatedProperties: false
    Statistics:
      type: object
      required: [vertices, welded_vertices, faces, parts, surface, crease, corner, iterations, mean_displacement, seconds]
      properties:
        vertices: {type: integer, minimum: 0}
        welded_vertices: {type: integer, minimum: 0}
        faces: {type: integer, minimum: 0}
        parts: {type: integer, minimum: 0}
        surface: {type: integer, minimum: 0}
        crease: {type: integer, minimum: 0}
        corner: {type: integer, minimum: 0}
        iterations: {type: integer, minimum: 0}
        mean_displacement: {type: number, minimum: 0}
        degenerate_faces: {type: integer, minimum: 0}
        boundary_edges: {type: integer, minimum: 0}
        nonmanifold_edges: {type: integer, minimum: 0}
        isolated_vertices: {type: integer, minimum: 0}
        seconds:
          type: object
          description: >-
            Seconds: denoise (the method with saliency), queued, run (read to written), saliency, and
            each stage the method times (GET /v1/info lists them; ntf: tensors, edges, smoothing, update).
          required: [saliency, denoise, queued, run]
          additionalProperties: {type: number, minimum: 0}
    Job:
      type: object
      required: [id, state, progress, stage, iteration, iterations_total, queue_position, attempts, created_at, parameters, input, links]
      properties:
        id: {type: string, pattern: '^[0-9a-f]{32}$'}
        state: {type: string, enum: [queued, running, succeeded, failed, cancelled]}
        progress: {type: number, minimum: 0, maximum: 1, description: Never decreases.}
        stage: {type: string, description: 'queued, reading, denoise, saliency, writing, or the terminal state'}
        iteration: {type: integer, minimum: 0}
        iterations_total: {type: integer, minimum: 0}
        queue_position: {type: integer, minimum: -1, description: 0-based place in the queue (of the cluster); -1 when not queued.}
        replica: {type: string, description: 'While running: the replica (--replica-id) that runs it.'}
        attempts: {type: integer, minimum: 0, description: 'Runs begun. A run cut off by a lost replica or a restart is begun again from the stored input, up to the server''s --max-attempts.'}
        created_at: {type: string, format: date-time}
        started_at: {type: string, format: date-time}
        finished_at: {type: string, format: date-time}
        parameters: {$ref: '#/components/schemas/JobParameters'}
        input:
          type: object
          required: [format, bytes]
          properties:
            format: {$ref: 'tables.schema.json#/$defs/InputFormat'}
            bytes: {type: integer, minimum: 0}
        result:
          type: object
          required: [format, bytes]
          properties:
            format: {$ref: 'tables.schema.json#/$defs/OutputFormat'}
            bytes: {type: integer, minimum: 0}
        statistics: {$ref: '#/components/schemas/Statistics'}
        error: {$ref: '#/components/schemas/Problem'}
        links:
          type: object
          required: [self, events]
          properties:
            self: {type: string}
            events: {type: string}
            result: {type: string}
      examples:
        - id: 3f2a0c9e8b7d41c6a5e4f3b2a1c0d9e8
          state: running
          progress: 0.51
          stage: denoise
          iteration: 21
          iterations_total: 40
          queue_position: -1
          attempts: 1
          created_at: '2026-12-14T02:41:44Z'
          started_at: '2026-12-14T02:41:44Z'
          parameters: {method: ntf, crease_angle: 10, iterations: 40, tensor_iterations: 3, stop_tolerance: 0, output: glb, draco: false}
          input: {format: glb, bytes: 233800}
          links: {self: /v1/jobs/3f2a0c9e8b7d41c6a5e4f3b2a1c0d9e8, events: /v1/jobs/3f2a0c9e8b7d41c6a5e4f3b2a1c0d9e8/events}
    JobList:
      type: object
      required: [jobs]
      properties:
        jobs:
          type: array
          items: {$ref: '#/components/schemas/Job'}
        next_page_token: {type: string, description: Present when more jobs follow; pass it as page_token.}
        links:
          type: object
          required: [next]
          properties:
            next: {type: string, description: The next page's URL.}
    Info:
      type: object
      required: [name, version, methods, input_formats, output_formats, limits, auth]
      properties:
        name: {type: string}
        version: {type: string}
        methods:
          type: array
          items:
            type: object
            required: [name, default, description, parameters, stages]
            properties:
              name: {$ref: 'tables.schema.json#/$defs/MethodName'}
              default: {type: boolean}
              description: {type: string}
              parameters:
                type: object
                description: Each parameter as a JSON Schema (type, range, default, description, unit).
                additionalProperties: {type: object, required: [type, default, description]}
              stages: {type: array, items: {type: string}}
        input_formats: {type: array, items: {type: string}}
        output_formats: {type: array, items: {type: string}}
        limits:
          type: object
          required: [max_upload_bytes, max_vertices, sync_max_vertices, queue_size, workers, retention_seconds]
          additionalProperties: {type: integer, minimum: 0}
        auth: {type: string, enum: [none, api-key]}
    Health:
      type: object
      required: [status]
      properties:
        status: {type: string}
