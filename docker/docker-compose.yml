# The ik6r-teleop demo: ik6r-server and a simulated Dynamixel bus (ik6r-mockboard) on TCP,
# as a ser2net-style serial server would be. From the repository root:
#   export IK6R_TOKEN=$(openssl rand -hex 16)     # any secret of your own
#   docker compose -f docker/docker-compose.yml up --build      (Compose v2, the docker plugin)
#   docker-compose -f docker/docker-compose.yml up --build      (Compose 1.29, Debian bookworm's)
# then open http://127.0.0.1:8080/?token=$IK6R_TOKEN once (the page keeps it in a cookie).
# The server binds 0.0.0.0 inside its container, so it insists on a token; there is no
# default: compose refuses to start without IK6R_TOKEN. The port is published on the host's
# loopback only.

x-ik6r-image: &ik6r-image
  image: ik6r-teleop:latest
  build:
    context: ..
    dockerfile: docker/Dockerfile
    # apt and npm during the build use the host's network directly (no bridge, no NAT rules
    # needed: the live test's dockerd runs with --iptables=false).
    network: host
  read_only: true
  cap_drop: [ALL]
  security_opt: ["no-new-privileges:true"]
  restart: unless-stopped

services:
  mockboard:
    <<: *ik6r-image
    command: ["ik6r-mockboard", "--listen", "tcp://0.0.0.0:5555"]
    expose: ["5555"]
    healthcheck:
      # Listening on 5555 (0x15B3, state 0A), read from the kernel's socket table: a test
      # connection would take the mock board's single client slot away from the server.
      test: ["CMD-SHELL", "grep -qE '^ *[0-9]+: [0-9A-F]{8}:15B3 [0-9A-F]{8}:0000 0A ' /proc/net/tcp"]
      interval: 5s
      timeout: 3s
      retries: 10
      start_period: 5s

  server:
    <<: *ik6r-image
    command:
      - ik6r-server
      - --serial
      - tcp://mockboard:5555
      - --bind
      - 0.0.0.0
      - --port
      - "8080"
      - --web-root
      - /opt/ik6r/web
      - --token
      - "${IK6R_TOKEN:?set IK6R_TOKEN to an access token of your choice}"
    environment:
      # The image's health check (GET /api/v1/info) sends it.
      IK6R_TOKEN: "${IK6R_TOKEN:?set IK6R_TOKEN to an access token of your choice}"
    ports:
      # Host side loopback only. Keep the container port 8080: the server allows the Origin
      # http://127.0.0.1:8080 for the page's WebSocket (another host port needs --allow-origin).
      - "127.0.0.1:8080:8080"
    depends_on:
      mockboard:
        condition: service_healthy
