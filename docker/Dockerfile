# meshdenoise-server image. Built from the same scripts CI runs (scripts/setup.sh, build.sh),
# so a green CI run has exercised every build step here.
#   docker build -f docker/Dockerfile -t meshdenoise .
#   docker run -p 8080:8080 -e MESHDENOISE_API_KEY=... -v meshdenoise-data:/var/lib/meshdenoise meshdenoise
# The server binds 0.0.0.0 in the container and so refuses to start without an API key.
FROM debian:bookworm-slim AS build
WORKDIR /src
COPY scripts/ scripts/
RUN bash scripts/setup.sh
COPY . .
RUN BUILD_DIR=/src/build bash scripts/build.sh -DMESHDENOISE_BUILD_TESTS=OFF -DMESHDENOISE_BUILD_BENCH=OFF

FROM debian:bookworm-slim
# Runtime libraries only: the same packages' shared objects, without compilers or headers.
RUN apt-get update -q && apt-get install -y -q --no-install-recommends \
      libdraco7 libspdlog1.10 libcpp-httplib0.11 libpqxx-6.4 libgomp1 ca-certificates curl \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --home /var/lib/meshdenoise --create-home meshdenoise
COPY --from=build /src/build/bin/meshdenoise /src/build/bin/meshdenoise-server /usr/local/bin/
USER meshdenoise
ENV MESHDENOISE_HOST=0.0.0.0 \
    MESHDENOISE_PORT=8080 \
    MESHDENOISE_DATA_DIR=/var/lib/meshdenoise/data
VOLUME ["/var/lib/meshdenoise"]
EXPOSE 8080
# Shell form, so the probe follows MESHDENOISE_PORT as the container is run.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD curl -fsS "http://127.0.0.1:${MESHDENOISE_PORT}/healthz" || exit 1
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/meshdenoise-server"]
