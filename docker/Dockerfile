# lightcast's container image. Build from the repository root:
#   docker build -f docker/Dockerfile -t lightcast .
#   podman build --format docker -f docker/Dockerfile -t lightcast .   (docker format: HEALTHCHECK)
#
# Two stages on debian:bookworm-slim. The build stage installs the -dev packages with the
# project's own tools/install-deps.sh (--build-only: no test, benchmark or Mesa packages) and
# builds the README's preset `release` with tests and benchmarks off. The runtime stage installs
# only the Debian packages that own the shared libraries the binaries link (found by ldd + dpkg
# in the build stage, so a library added to the build is never forgotten here), plus tini.

FROM debian:bookworm-slim AS build
ARG BUILD_JOBS=2
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
# The package list alone first, so that editing the sources does not reinstall the toolchain.
COPY tools/install-deps.sh tools/install-deps.sh
RUN bash tools/install-deps.sh --build-only && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake --preset release -DLIGHTCAST_BUILD_TESTS=OFF -DLIGHTCAST_BUILD_BENCH=OFF \
        -DLIGHTCAST_MESA_TESTS=OFF \
 && cmake --build --preset release -j"${BUILD_JOBS}"
# /out/bin: the programs, stripped; /out/runtime-packages: the Debian packages owning every
# shared library they load (dpkg knows some files by their /lib path, some by /usr/lib).
RUN mkdir -p /out/bin \
 && install -s build/release/server/lightcast-server build/release/cli/lightcast /out/bin/ \
 && for lib in $(ldd /out/bin/* | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | sort -u); do \
      dpkg -S "$lib" 2>/dev/null || dpkg -S "$(readlink -f "$lib")" 2>/dev/null \
        || dpkg -S "/usr$lib" 2>/dev/null || dpkg -S "${lib#/usr}" 2>/dev/null \
        || { echo "no package owns $lib" >&2; exit 1; }; \
    done | cut -d: -f1 | sort -u > /out/runtime-packages \
 && echo "runtime packages: $(tr '\n' ' ' < /out/runtime-packages)"

FROM debian:bookworm-slim
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /out/runtime-packages /tmp/runtime-packages
# tini: PID 1 that forwards SIGTERM to the server and reaps, so `docker stop` drains it.
RUN apt-get update \
 && apt-get install -y --no-install-recommends tini $(cat /tmp/runtime-packages) \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages \
 && useradd --system --uid 10001 --user-group --no-create-home --shell /usr/sbin/nologin lightcast
COPY --from=build /out/bin/ /usr/local/bin/
COPY examples/ /usr/share/lightcast/examples/
USER 10001:10001
WORKDIR /tmp
# Configuration: LIGHTCAST_* variables (lightcast-server --help lists them all), e.g.
#   docker run -e LIGHTCAST_MAX_PIXELS=16777216 -e LIGHTCAST_LOG_LEVEL=debug ...
# A bad or unknown value: one JSON log line naming it, exit 2, before listening. Threads follow
# the container's CPU limit (cgroup quota) unless LIGHTCAST_WORKERS/LIGHTCAST_RENDER_THREADS say.
# The playground page is at http://<host>:8080/ (compiled into the binary); LIGHTCAST_PLAYGROUND=off
# turns it off.
ENV LIGHTCAST_HOST=0.0.0.0 \
    LIGHTCAST_PORT=8080
EXPOSE 8080
# GET /v1/health on LIGHTCAST_PORT by the server binary itself: no curl in the image.
HEALTHCHECK --interval=10s --timeout=3s --start-period=10s --retries=3 \
  CMD ["/usr/local/bin/lightcast-server", "--health-check"]
# tini as PID 1 forwards SIGTERM (docker stop, Kubernetes) to the server, which stops accepting,
# turns /v1/ready to 503, finishes what is in flight (LIGHTCAST_DRAIN_TIMEOUT_MS) and exits 0.
ENTRYPOINT ["/usr/bin/tini", "--", "/usr/local/bin/lightcast-server"]
