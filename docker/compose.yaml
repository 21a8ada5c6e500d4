# lightcast behind nginx: N stateless replicas (default 3), one published port.
#   docker compose -f docker/compose.yaml up --build            # http://localhost:8080
#   LC_REPLICAS=5 docker compose -f docker/compose.yaml up -d   # (then restart lb: it resolves
#                                                               #  the replicas once, at start)
# LC_* names, not LIGHTCAST_*: the server refuses unknown LIGHTCAST_* variables, and these are
# read by compose from your shell, not by the server.
name: lightcast

services:
  lightcast:
    image: localhost/lightcast:latest
    build:
      context: ..
      dockerfile: docker/Dockerfile
    deploy:
      replicas: ${LC_REPLICAS:-3}
      resources:
        limits:
          cpus: "${LC_CPUS:-2}"  # the server sizes its thread pools from this quota
          memory: 4g
    environment:
      LIGHTCAST_LOG_LEVEL: info
      LIGHTCAST_MAX_BODY_BYTES: "268435456"  # nginx.conf: client_max_body_size 256m
      LIGHTCAST_DEADLINE_MS: "60000"         # nginx.conf: proxy_read_timeout 75s
      LIGHTCAST_DRAIN_TIMEOUT_MS: "25000"
    # SIGTERM, then this long to drain before SIGKILL: longer than the drain timeout.
    stop_grace_period: 30s
    # A replica that crashes or is killed comes back by itself; nginx retries its requests on the
    # others meanwhile (nginx.conf, proxy_next_upstream).
    restart: unless-stopped
    expose:
      - "8080"
    # The image's HEALTHCHECK (lightcast-server --health-check, GET /v1/health) applies.

  lb:
    image: localhost/lightcast-nginx:latest
    build:
      context: .
      dockerfile: nginx.Dockerfile
    volumes:
      - ./nginx.conf:/etc/nginx/nginx.conf:ro
    ports:
      - "${LC_PORT:-8080}:8080"
    depends_on:
      lightcast:
        condition: service_healthy  # nginx resolves `lightcast` at start: all replicas up first
    stop_grace_period: 80s  # nginx.conf's longest request (proxy_next_upstream_timeout)
    restart: unless-stopped
