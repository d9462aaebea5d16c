# kubectl apply -f docker/k8s/meshdenoise.yaml
# One replica per volume: the job store is a local folder (ReadWriteOnce). Put an Ingress (nginx,
# with the settings of docker/nginx.conf: request buffering, header and body timeouts,
# limit-connections) in front; the server refuses to start on 0.0.0.0 without the API key below.
apiVersion: v1
kind: Secret
metadata:
  name: meshdenoise
type: Opaque
stringData:
  api-key: change-me
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: meshdenoise-data
spec:
  accessModes: [ReadWriteOnce]
  resources:
    requests:
      storage: 20Gi
---
apiVersion: apps/v1
kind: StatefulSet
metadata:
  name: meshdenoise
spec:
  serviceName: meshdenoise
  replicas: 1
  selector:
    matchLabels: {app: meshdenoise}
  template:
    metadata:
      labels: {app: meshdenoise}
    spec:
      terminationGracePeriodSeconds: 40   # > MESHDENOISE_SHUTDOWN_GRACE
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
            # behind an Ingress every connection comes from it: its own limits apply per client
            - {name: MESHDENOISE_MAX_CONNECTIONS_PER_CLIENT, value: "0"}
            - name: MESHDENOISE_API_KEY
              valueFrom: {secretKeyRef: {name: meshdenoise, key: api-key}}
          resources:
            requests: {cpu: "2", memory: 4Gi}
            limits: {cpu: "2", memory: 8Gi}
          livenessProbe:
            httpGet: {path: /healthz, port: http}
            periodSeconds: 10
          readinessProbe:
            httpGet: {path: /readyz, port: http}
            periodSeconds: 5
            failureThreshold: 2
          volumeMounts:
            - {name: data, mountPath: /var/lib/meshdenoise}
      volumes:
        - name: data
          persistentVolumeClaim: {claimName: meshdenoise-data}
---
apiVersion: v1
kind: Service
metadata:
  name: meshdenoise
spec:
  selector: {app: meshdenoise}
  ports:
    - {name: http, port: 80, targetPort: http}
