# docker compose -f docker/compose.yaml up --build
# MESHDENOISE_API_KEY must be set in the environment (the server refuses to serve beyond
# loopback without one). nginx (docker/nginx.conf) is the only published port: it buffers
# requests and times out slow clients before they reach the server.
services:
  meshdenoise:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    environment:
      MESHDENOISE_WORKERS: "2"
      MESHDENOISE_THREADS_PER_JOB: "1"
      MESHDENOISE_MAX_UPLOAD_BYTES: "268435456"
      MESHDENOISE_RETENTION: "86400"
      MESHDENOISE_API_KEY: "${MESHDENOISE_API_KEY:?set MESHDENOISE_API_KEY}"
      # every connection comes from nginx: the per-address limit is nginx's limit_conn
      MESHDENOISE_MAX_CONNECTIONS_PER_CLIENT: "0"
    volumes:
      - meshdenoise-data:/var/lib/meshdenoise
    stop_grace_period: 40s       # > MESHDENOISE_SHUTDOWN_GRACE (30 s)
    restart: unless-stopped
  nginx:
    image: nginx:1.22
    depends_on: [meshdenoise]
    ports:
      - "127.0.0.1:8080:8080"   # loopback only; add TLS in docker/nginx.conf to expose it
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    restart: unless-stopped
volumes:
  meshdenoise-data: {}
