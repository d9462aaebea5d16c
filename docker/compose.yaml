# docker compose -f docker/compose.yaml up --build
services:
  meshdenoise:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:8080:8080"   # loopback only; put a TLS reverse proxy in front to expose it
    environment:
      MESHDENOISE_WORKERS: "2"
      MESHDENOISE_THREADS_PER_JOB: "1"
      MESHDENOISE_MAX_UPLOAD_BYTES: "268435456"
      MESHDENOISE_RETENTION: "86400"
      # MESHDENOISE_API_KEY: set one before exposing the service beyond this host
    volumes:
      - meshdenoise-data:/var/lib/meshdenoise
    stop_grace_period: 40s       # > MESHDENOISE_SHUTDOWN_GRACE (30 s)
    restart: unless-stopped
volumes:
  meshdenoise-data: {}
