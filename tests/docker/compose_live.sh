#!/usr/bin/env bash
# The README's Docker demo, live (ctest docker.live_compose, label docker-live): starts a
# dockerd of its own, builds the image through docker/docker-compose.yml, brings it up with a
# token, waits for the server's health check, then from this machine: the page in chromium at
# http://127.0.0.1:8080/?token=..., REST and WebSocket (tests/docker/live_checks.py), and an
# e-stop; then `down`, and the dockerd is stopped. Traffic goes only to 127.0.0.1 and to the
# two containers it started.
#   tests/docker/compose_live.sh SOURCE_DIR WORK_DIR
# Its dockerd: --data-root under WORK_DIR (or IK6R_DOCKER_DATA_ROOT, kept, for a developer's
# build cache), its own --exec-root and socket (/var/run/ik6r-docker.sock), --iptables=false so
# this machine's firewall stays as it was (the compose network and the published loopback port
# work without it; the build uses the host's network). No image registry is reachable here:
# debian:bookworm and debian:bookworm-slim are made with scripts/bookworm-root and imported
# (IK6R_BOOKWORM_TAR, IK6R_BOOKWORM_SLIM_TAR: tarballs to reuse, e.g. the fresh-machine
# check's). Exit 77 (skipped) only where dockerd cannot start: not root, not installed, or it
# does not come up.
set -euo pipefail
SRC=$(cd "$1" && pwd)
WORK=$2
SKIP=77
PORT=8080
skip() { echo "SKIP: $*"; exit "$SKIP"; }
say() { echo "compose-live: $*"; }

[ "$(id -u)" -eq 0 ] || skip "starting a dockerd of its own needs root"
DOCKERD=$(command -v dockerd) || skip "dockerd is not installed (Debian package docker.io)"
# The docker.io client next to it (another docker CLI earlier on PATH may not match the engine).
DOCKER=/usr/bin/docker
[ -x "$DOCKER" ] || DOCKER=$(command -v docker) || skip "no docker client (Debian package docker.io)"
COMPOSE=()
if command -v docker-compose >/dev/null; then COMPOSE=(docker-compose)          # Debian bookworm's 1.29
elif "$DOCKER" compose version >/dev/null 2>&1; then COMPOSE=("$DOCKER" compose)  # the v2 plugin
else echo "neither docker-compose nor the docker compose plugin is installed" >&2; exit 1; fi
if (exec 3<>/dev/tcp/127.0.0.1/$PORT) 2>/dev/null; then
  echo "something already listens on 127.0.0.1:$PORT, the port the compose file publishes" >&2
  exit 1
fi

rm -rf "$WORK"
mkdir -p "$WORK"
DATA=${IK6R_DOCKER_DATA_ROOT:-$WORK/data}
# /var/run is a link to /run: the real paths, as /proc/mounts names them.
EXEC=$(realpath -m /var/run/ik6r-docker-exec)
SOCK=/var/run/ik6r-docker.sock
DATA=$(realpath -m "$DATA")
export DOCKER_HOST=unix://$SOCK
unset DOCKER_CONTEXT DOCKER_CONFIG COMPOSE_FILE COMPOSE_PROJECT_NAME
PROJECT=ik6rlive
TOKEN=live-$(od -An -N8 -tx1 /dev/urandom | tr -d ' \n')
FILE=$SRC/docker/docker-compose.yml
DOCKERD_PID=""
UP=0

compose() { IK6R_TOKEN=$TOKEN "${COMPOSE[@]}" -p "$PROJECT" -f "$FILE" "$@"; }
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  if [ "$UP" -eq 1 ]; then
    compose logs --no-color --tail=30 > "$WORK/compose.log" 2>&1 || true
    [ "$rc" -ne 0 ] && cat "$WORK/compose.log"
    compose down --volumes --timeout 10 >/dev/null 2>&1 || true
  fi
  if [ -n "$DOCKERD_PID" ]; then
    kill -TERM "$DOCKERD_PID" 2>/dev/null || true
    for _ in $(seq 60); do kill -0 "$DOCKERD_PID" 2>/dev/null || break; sleep 0.5; done
    kill -KILL "$DOCKERD_PID" 2>/dev/null || true
    wait "$DOCKERD_PID" 2>/dev/null || true
    say "dockerd stopped"
  fi
  # Nothing of its own may stay mounted (overlay layers, the exec root's netns files).
  grep -E " ($DATA|$EXEC)[/ ]" /proc/mounts | awk '{print $2}' | sort -r | xargs -r -n1 umount -l 2>/dev/null || true
  rm -rf "$EXEC" "$SOCK"
  [ -z "${IK6R_DOCKER_DATA_ROOT:-}" ] && rm -rf "$DATA"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

if [ -S "$SOCK" ] && "$DOCKER" info >/dev/null 2>&1; then
  echo "a dockerd already answers on $SOCK (another run of this test?)" >&2
  exit 1
fi
rm -rf "$EXEC" "$SOCK"
mkdir -p "$DATA" "$EXEC"
t0=$SECONDS
"$DOCKERD" --data-root "$DATA" --exec-root "$EXEC" -H "unix://$SOCK" --pidfile "$WORK/dockerd.pid" \
  --iptables=false --ip-masq=false --ip6tables=false > "$WORK/dockerd.log" 2>&1 &
DOCKERD_PID=$!
for _ in $(seq 60); do
  "$DOCKER" info >/dev/null 2>&1 && break
  kill -0 "$DOCKERD_PID" 2>/dev/null || break
  sleep 1
done
if ! "$DOCKER" info >/dev/null 2>&1; then
  tail -n 20 "$WORK/dockerd.log"
  skip "dockerd cannot start on this machine (its log above)"
fi
say "dockerd $("$DOCKER" version -f '{{.Server.Version}}') up in $((SECONDS - t0)) s (data root $DATA)"

# The base images, made locally (no registry): the fresh-machine root and its slim sibling.
t0=$SECONDS
for spec in "debian:bookworm|${IK6R_BOOKWORM_TAR:-$WORK/bookworm.tar}|" "debian:bookworm-slim|${IK6R_BOOKWORM_SLIM_TAR:-$WORK/bookworm-slim.tar}|--slim"; do
  IFS='|' read -r image tar flag <<< "$spec"
  if ! "$DOCKER" image inspect "$image" >/dev/null 2>&1; then
    "$SRC/scripts/bookworm-root" $flag "$tar"
    "$DOCKER" import --change 'CMD ["bash"]' "$tar" "$image" >/dev/null
  fi
done
say "base images debian:bookworm and debian:bookworm-slim ready in $((SECONDS - t0)) s"

t0=$SECONDS
say "${COMPOSE[*]} build (docker/Dockerfile through the compose file)"
compose build 2>&1 | tee "$WORK/build.log"
[ "${PIPESTATUS[0]}" -eq 0 ] || { echo "the image does not build" >&2; exit 1; }
BUILD_S=$((SECONDS - t0))
# The build stage's image: the classic builder's last layer before the runtime stage's FROM
# (its size next to the runtime image's; the build stage is never tagged).
stage=$(awk '/^Step [0-9]+\/[0-9]+ : FROM /{n++} n==1 && /^ ---> [0-9a-f]+$/{id=$2} n==2{print id; exit}' "$WORK/build.log")
size() { "$DOCKER" image inspect -f '{{.Size}}' "$1" 2>/dev/null | awk '{printf "%.0f MB", $1 / 1e6}'; }
say "image built in $BUILD_S s: build stage ${stage:-?} $( [ -n "$stage" ] && size "$stage"), runtime ik6r-teleop:latest $(size ik6r-teleop:latest)"

t0=$SECONDS
UP=1
compose up -d
server=$(compose ps -q server)
health=""
for _ in $(seq 120); do
  health=$("$DOCKER" inspect -f '{{.State.Health.Status}}' "$server")
  [ "$health" = healthy ] && break
  [ "$("$DOCKER" inspect -f '{{.State.Running}}' "$server")" = true ] || break
  sleep 1
done
[ "$health" = healthy ] || { echo "the server container is not healthy: $health" >&2; exit 1; }
say "up and healthy in $((SECONDS - t0)) s"

t0=$SECONDS
/usr/bin/python3 "$SRC/tests/docker/live_checks.py" "http://127.0.0.1:$PORT" "$TOKEN"
NODE=$(command -v node || command -v nodejs)
# Its harness exits 77 when chromium or playwright-core is missing: here that is a failure.
rc=0
"$NODE" "$SRC/tests/docker/page.mjs" "http://127.0.0.1:$PORT" "$TOKEN" || rc=$?
[ "$rc" -eq 0 ] || { echo "the page check failed (exit $rc)" >&2; exit 1; }
say "checks from the host in $((SECONDS - t0)) s"
compose down --volumes --timeout 10
UP=0
say "down; OK"
