# docker compose -f docker/compose.cluster.yaml up --build
# A cluster: three meshdenoise replicas sharing one PostgreSQL job store, behind the nginx front
# of docker/nginx.conf (round-robin). Any replica serves any job; a replica that stops loses no
# job (another runs it again after its lease). MESHDENOISE_API_KEY and MESHDENOISE_DB_PASSWORD
# must be set in the environment. Add replicas by copying a block (each needs its own
# MESHDENOISE_REPLICA_ID); the network alias puts every one of them behind nginx's upstream.
x-replica: &replica
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: meshdenoise:0.1.0
  depends_on: [db]
  networks:
    default:
      aliases: [meshdenoise]   # nginx resolves the name to every replica
  stop_grace_period: 40s       # > MESHDENOISE_SHUTDOWN_GRACE (30 s)
  restart: unless-stopped
x-replica-env: &replica-env
  MESHDENOISE_DATABASE_URL: "postgresql://meshdenoise:${MESHDENOISE_DB_PASSWORD:?set MESHDENOISE_DB_PASSWORD}@db:5432/meshdenoise"
  MESHDENOISE_WORKERS: "2"
  MESHDENOISE_THREADS_PER_JOB: "1"
  MESHDENOISE_QUEUE_SIZE: "192"          # for the whole cluster
  MESHDENOISE_LEASE_SECONDS: "15"
  MESHDENOISE_MAX_UPLOAD_BYTES: "268435456"
  MESHDENOISE_RETENTION: "86400"
  MESHDENOISE_API_KEY: "${MESHDENOISE_API_KEY:?set MESHDENOISE_API_KEY}"
  # every connection comes from nginx: the per-address limit is nginx's limit_conn
  MESHDENOISE_MAX_CONNECTIONS_PER_CLIENT: "0"
services:
  db:
    image: postgres:15
    environment:
      POSTGRES_USER: meshdenoise
      POSTGRES_PASSWORD: "${MESHDENOISE_DB_PASSWORD:?set MESHDENOISE_DB_PASSWORD}"
      POSTGRES_DB: meshdenoise
    volumes:
      - meshdenoise-db:/var/lib/postgresql/data
    restart: unless-stopped
  meshdenoise-1:
    <<: *replica
    environment: {<<: *replica-env, MESHDENOISE_REPLICA_ID: meshdenoise-1}
  meshdenoise-2:
    <<: *replica
    environment: {<<: *replica-env, MESHDENOISE_REPLICA_ID: meshdenoise-2}
  meshdenoise-3:
    <<: *replica
    environment: {<<: *replica-env, MESHDENOISE_REPLICA_ID: meshdenoise-3}
  nginx:
    image: nginx:1.22
    depends_on: [meshdenoise-1, meshdenoise-2, meshdenoise-3]
    ports:
      - "127.0.0.1:8080:8080"   # loopback only; add TLS in docker/nginx.conf to expose it
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    restart: unless-stopped
volumes:
  meshdenoise-db: {}
