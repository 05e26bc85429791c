# The ik6r-teleop image: ik6r-server, ik6r-mockboard, the ik6r CLI and the page.
# Build it from the repository root (the compose file does this for you):
#   docker build -f docker/Dockerfile -t ik6r-teleop .
#   docker run --rm -p 127.0.0.1:8080:8080 -e IK6R_TOKEN=your-secret ik6r-teleop
# The default command serves the page with the mock board inside the container; the compose
# file runs the mock board as its own service on TCP instead.

# --- build: the README's own first command, so the image cannot drift from it -------------
FROM debian:bookworm AS build
ENV DEBIAN_FRONTEND=noninteractive
# The server-only profile of setup: the compilers and libraries of the three programs and npm
# for three.js; no tests, benchmarks, firmware, browser, QEMU or docker tools (scripts/setup
# --help). Its own build folder: a build/ copied in from a checkout is never reused.
ENV IK6R_BUILD_DIR=/build
WORKDIR /src
COPY . .
# Checked against README.md by docker/check_docker.py (ctest label docker).
RUN scripts/setup --no-run --server-only
# What the runtime needs, gathered in one tree: the programs, the page with three.js only (the
# browser-test packages stay behind), and the arm description files for --arm. The Debian
# packages that own the programs' shared libraries are listed for the runtime stage, so a new
# library dependency needs no edit here.
RUN mkdir -p /stage/bin \
 && cp /build/backend/ik6r-server /build/serial/ik6r-mockboard /build/backend/cli/ik6r /stage/bin/ \
 && cp -a web /stage/web \
 && rm -rf /stage/web/test \
 && find /stage/web/node_modules -mindepth 1 -maxdepth 1 ! -name three -exec rm -rf {} + \
 && test -f /stage/web/node_modules/three/build/three.module.js \
 && cp -a solver/arms /stage/arms \
 && for f in /stage/bin/*; do ldd "$f"; done \
    | awk '$2 == "=>" && $3 ~ /^\// {print $3}' | xargs -r realpath | xargs -rn1 basename | sort -u \
    | sed "s|^|*/$(gcc -print-multiarch)/|" | xargs -r dpkg -S | cut -d: -f1 | sort -u > /runtime-packages \
 && grep -q . /runtime-packages

# --- runtime -------------------------------------------------------------------------------
FROM debian:bookworm-slim AS runtime
# The shared libraries found above (the ldd check fails the build if one is still missing),
# and curl for the health check.
COPY --from=build /runtime-packages /tmp/runtime-packages
RUN apt-get update \
 && apt-get install -y --no-install-recommends curl ca-certificates $(cat /tmp/runtime-packages) \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages
COPY --from=build /stage /opt/ik6r
RUN ! ldd /opt/ik6r/bin/* | grep 'not found' \
 && useradd --system --uid 10001 --home-dir /nonexistent --no-create-home --shell /usr/sbin/nologin ik6r
ENV PATH=/opt/ik6r/bin:$PATH
USER ik6r
EXPOSE 8080
# Off loopback the API needs the token; the health check sends the one the server was given.
HEALTHCHECK --interval=10s --timeout=3s --start-period=20s --retries=3 \
  CMD curl -fsS -o /dev/null -H "Authorization: Bearer ${IK6R_TOKEN}" http://127.0.0.1:8080/api/v1/info || exit 1
# Binding 0.0.0.0 inside the container is what makes the published port reachable; the server
# then insists on a token, taken from IK6R_TOKEN (no default: the container refuses to start).
CMD ["sh", "-c", "exec ik6r-server --bind 0.0.0.0 --port 8080 --serial mock --web-root /opt/ik6r/web --token \"${IK6R_TOKEN:?set IK6R_TOKEN, the access token, e.g. docker run -e IK6R_TOKEN=...}\""]
