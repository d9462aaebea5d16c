# kubectl apply -f docker/k8s/meshdenoise.yaml
# Three replicas sharing one PostgreSQL job store: any pod serves any job, and a pod that is
# killed, evicted or rescheduled loses no job (another runs it again once its 15 s lease runs
# out). Put an Ingress (nginx, with the settings of docker/nginx.conf: request buffering, header
# and body timeouts, limit-connections, proxy_buffering off for /v1/jobs/*/events) in front.
#
# The database: a managed PostgreSQL 13 or newer (Cloud SQL, RDS, Azure Database, ...) or an
# operator's cluster. Give meshdenoise a database and a role that may create tables in it: the
# replicas create and migrate their schema on start (under an advisory lock, so starting together
# is safe). Size it for the uploads and results kept for MESHDENOISE_RETENTION (chunks of 4 MiB
# in meshdenoise_chunks); put sslmode=require in the URL when the database is not in the cluster.
# Without a database (one replica, the embedded store): drop MESHDENOISE_DATABASE_URL, set
# replicas: 1 and mount a ReadWriteOnce volume at /var/lib/meshdenoise.
apiVersion: v1
kind: Secret
metadata:
  name: meshdenoise
type: Opaque
stringData:
  api-key: change-me
  database-url: postgresql://meshdenoise:change-me@postgres.example.internal:5432/meshdenoise?sslmode=require
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: meshdenoise
spec:
  replicas: 3
  selector:
    matchLabels: {app: meshdenoise}
  strategy:
    rollingUpdate: {maxUnavailable: 1, maxSurge: 1}
  template:
    metadata:
      labels: {app: meshdenoise}
    spec:
      terminationGracePeriodSeconds: 40   # > MESHDENOISE_SHUTDOWN_GRACE; unfinished jobs go back to the queue
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        fsGroup: 10001
      containers:
        - name: meshdenoise
          image: meshdenoise:0.1.0
          ports:
            - {name: http, containerPort: 8080}
          env:
            - {name: MESHDENOISE_WORKERS, value: "2"}
            - {name: MESHDENOISE_THREADS_PER_JOB, value: "1"}
            - {name: MESHDENOISE_SHUTDOWN_GRACE, value: "30"}
            - {name: MESHDENOISE_QUEUE_SIZE, value: "192"}   # for the whole cluster
            - {name: MESHDENOISE_LEASE_SECONDS, value: "15"}
            # the pod's name: what /metrics and GET /v1/jobs/{id} call this replica
            - name: MESHDENOISE_REPLICA_ID
              valueFrom: {fieldRef: {fieldPath: metadata.name}}
            # behind an Ingress every connection comes from it: its own limits apply per client
            - {name: MESHDENOISE_MAX_CONNECTIONS_PER_CLIENT, value: "0"}
            - name: MESHDENOISE_API_KEY
              valueFrom: {secretKeyRef: {name: meshdenoise, key: api-key}}
            - name: MESHDENOISE_DATABASE_URL
              valueFrom: {secretKeyRef: {name: meshdenoise, key: database-url}}
          resources:
            requests: {cpu: "2", memory: 4Gi}
            limits: {cpu: "2", memory: 8Gi}
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 10
          readinessProbe:   # 503 while the database cannot be reached, the cluster's queue is full, or draining
            httpGet: {path: /readyz, port: http}
            periodSeconds: 5
            failureThreshold: 2
---
apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: meshdenoise
spec:
  minAvailable: 2
  selector:
    matchLabels: {app: meshdenoise}
---
apiVersion: v1
kind: Service
metadata:
  name: meshdenoise
spec:
  selector: {app: meshdenoise}
  ports:
    - {name: http, port: 80, targetPort: http}
