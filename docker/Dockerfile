# quadpatch-server image: build on Debian 12, run on slim Debian 12 as a non-root user.
#   docker build -f docker/Dockerfile -t quadpatch .        (from the repository root)
#   docker run --rm -p 8080:8080 quadpatch
# The runtime flags are the ones tests/deploy/run.sh starts its replicas with.

FROM debian:12 AS build
RUN apt-get update && apt-get install -y --no-install-recommends \
      build-essential cmake pkg-config ca-certificates \
      libcpp-httplib-dev nlohmann-json3-dev libopenmesh-dev libglpk-dev libeigen3-dev \
      libspdlog-dev libfmt-dev zlib1g-dev \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cmake -S . -B /build -DCMAKE_BUILD_TYPE=Release -DQP_BUILD_TESTS=OFF -DQP_BUILD_BENCHMARKS=OFF \
    && cmake --build /build -j"$(nproc)" --target quadpatch-server quadpatch \
    && mkdir -p /out/web \
    && cp /build/bin/quadpatch-server /build/bin/quadpatch /out/ \
    && if [ -d web ]; then cp -r web/. /out/web/; fi

FROM debian:12-slim AS runtime
# The binaries' shared libraries (as ldd lists them; their own dependencies come along) and
# curl for the HEALTHCHECK.
RUN apt-get update && apt-get install -y --no-install-recommends \
      libcpp-httplib0.11 libopenmesh1 libglpk40 libspdlog1.10 libfmt9 curl \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --uid 10001 --no-create-home --shell /usr/sbin/nologin quadpatch
COPY --from=build /out/quadpatch-server /out/quadpatch /usr/local/bin/
COPY --from=build /out/web /srv/quadpatch/web
USER 10001:10001
EXPOSE 8080
ENV SPDLOG_LEVEL=info
HEALTHCHECK --interval=10s --timeout=2s --start-period=5s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1
# 0.0.0.0: reachable from the load balancer's network; the replica flags of tests/deploy.
ENTRYPOINT ["quadpatch-server", "--host", "0.0.0.0", "--port", "8080", \
            "--static-dir", "/srv/quadpatch/web"]
