#!/usr/bin/env python3
"""Checks that the image and the compose file do what README.md says (ctest label docker).

    check_docker.py dockerfile   the build stage runs README's first command (+ --no-run), the
                                 runtime stage is Debian bookworm, non-root, health-checked on
                                 /api/v1/info and holds the three programs and three.js
    check_docker.py compose      `docker-compose config` accepts the file (exit 77 when
                                 docker-compose is not installed) and it wires the mock board,
                                 the token and the loopback-only port as documented
    check_docker.py self-test    the dockerfile check rejects drifted copies of the Dockerfile

No Docker engine is needed: nothing is built or started.
"""
import os
import re
import shutil
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SKIP = 77


def readme_commands(text):
    """The commands of the first sh block under '## The two commands', comments stripped."""
    section = re.search(r"^## The two commands\s*$(.*?)(?=^## |\Z)", text, re.M | re.S)
    if not section:
        raise ValueError("README.md has no '## The two commands' section")
    block = re.search(r"```sh\n(.*?)```", section.group(1), re.S)
    if not block:
        raise ValueError("README.md's '## The two commands' section has no ```sh block")
    commands = [line.split("#", 1)[0].strip() for line in block.group(1).splitlines()]
    commands = [c for c in commands if c]
    if len(commands) != 2:
        raise ValueError(f"README.md's two commands block holds {len(commands)} commands: {commands}")
    return commands


def dockerfile_stages(text):
    """[(from_line, [(instruction, arguments)])] with continuation lines joined."""
    joined = re.sub(r"\\\n", " ", text)
    stages = []
    for raw in joined.splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        instruction, _, args = line.partition(" ")
        instruction = instruction.upper()
        args = " ".join(args.split())
        if instruction == "FROM":
            stages.append((args, []))
        elif stages:
            stages[-1][1].append((instruction, args))
    return stages


def check_dockerfile(dockerfile_text, readme_text):
    """A list of problems (empty when the Dockerfile matches the README)."""
    problems = []
    setup, _test = readme_commands(readme_text)
    stages = dockerfile_stages(dockerfile_text)
    if len(stages) < 2:
        return [f"expected a multi-stage build, found {len(stages)} stage(s)"]
    for base, _ in stages:
        if not re.match(r"debian:bookworm(-slim)?(\s+AS\s+\S+)?$", base, re.I):
            problems.append(f"stage 'FROM {base}' is not Debian bookworm")

    build_runs = [args for instr, args in stages[0][1] if instr == "RUN"]
    wanted = f"{setup} --no-run"
    # README's first command with --no-run, and at most setup's own profile options after it
    # (--server-only: the image needs only the three programs).
    runs_setup = any(re.fullmatch(re.escape(wanted) + r"( --server-only)?", run) for run in build_runs)
    if not runs_setup:
        problems.append(f"the build stage has no 'RUN {wanted}' (README's first command is '{setup}'); "
                        f"its RUN lines are {build_runs}")

    final = stages[-1][1]
    users = [args for instr, args in final if instr == "USER"]
    if not users or users[-1] in ("root", "0") or users[-1].startswith("0:") or users[-1].startswith("root:"):
        problems.append("the runtime stage does not run as a non-root USER")
    health = [args for instr, args in final if instr == "HEALTHCHECK"]
    if not health or "/api/v1/info" not in health[-1]:
        problems.append("the runtime stage has no HEALTHCHECK on /api/v1/info")
    elif "curl" in health[-1] and not any(instr == "RUN" and re.search(r"apt-get install.*\bcurl\b", args)
                                          for instr, args in final):
        problems.append("the HEALTHCHECK uses curl but the runtime stage does not install it")
    if not any(instr == "COPY" and args.startswith("--from=") for instr, args in final):
        problems.append("the runtime stage copies nothing from the build stage")
    everything = " ".join(args for _, steps in stages for _, args in steps)
    for needed in ("backend/ik6r-server", "serial/ik6r-mockboard", "backend/cli/ik6r", "node_modules/three"):
        if needed not in everything:
            problems.append(f"'{needed}' does not reach the runtime image")
    return problems


def read(path):
    with open(path, encoding="utf-8") as f:
        return f.read()


def report(path, problems, ok_message):
    """Problems on stderr (exit status 1), or the one line that says what was checked."""
    for p in problems:
        print(f"{path}: {p}", file=sys.stderr)
    if not problems:
        print(ok_message)
    return 1 if problems else 0


def cmd_dockerfile():
    problems = check_dockerfile(read(os.path.join(ROOT, "docker", "Dockerfile")), read(os.path.join(ROOT, "README.md")))
    return report("docker/Dockerfile", problems,
                  "docker/Dockerfile runs README's setup command and builds the runtime image as documented")


def cmd_self_test():
    """Each drifted Dockerfile must be caught; the real one must pass."""
    dockerfile, readme = read(os.path.join(ROOT, "docker", "Dockerfile")), read(os.path.join(ROOT, "README.md"))
    setup = readme_commands(readme)[0]
    drifts = {
        "a second recipe instead of setup": re.sub(rf"RUN {re.escape(setup)} --no-run.*", "RUN cmake -S . -B /build", dockerfile),
        "setup without --no-run": dockerfile.replace(f"RUN {setup} --no-run", f"RUN {setup}"),
        "setup with another option": dockerfile.replace(f"RUN {setup} --no-run", f"RUN {setup} --no-run --keep-going"),
        "running as root": re.sub(r"^USER .*$", "USER root", dockerfile, flags=re.M),
        "health check elsewhere": dockerfile.replace("/api/v1/info", "/"),
        "another base image": dockerfile.replace("FROM debian:bookworm-slim", "FROM ubuntu:24.04"),
        "no mock board": dockerfile.replace("serial/ik6r-mockboard", "serial/other"),
        "README's command renamed": None,
    }
    failures = 0
    if check_dockerfile(dockerfile, readme):
        print("self-test: the real Dockerfile fails the check", file=sys.stderr)
        failures += 1
    for name, text in drifts.items():
        if text is None:
            problems = check_dockerfile(dockerfile, readme.replace(setup, setup + "-renamed", 1))
        else:
            if text == dockerfile:
                print(f"self-test: drift '{name}' did not change the Dockerfile (update the self-test)", file=sys.stderr)
                failures += 1
                continue
            problems = check_dockerfile(text, readme)
        print(f"self-test: {name}: {'caught' if problems else 'MISSED'}")
        failures += 0 if problems else 1
    return 1 if failures else 0


def compose_config(compose_file, env):
    return subprocess.run(["docker-compose", "-f", compose_file, "config"], capture_output=True, text=True,
                          env=env, timeout=120)


def cmd_compose():
    if not shutil.which("docker-compose"):
        print("docker-compose is not installed; skipping", file=sys.stderr)
        return SKIP
    import yaml  # python3-yaml comes with Debian's docker-compose

    compose_file = os.path.join(ROOT, "docker", "docker-compose.yml")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("IK6R_", "COMPOSE_", "DOCKER_"))}
    problems = []

    refused = compose_config(compose_file, env)
    if refused.returncode == 0 or "IK6R_TOKEN" not in refused.stderr:
        problems.append("without IK6R_TOKEN the compose file should be refused, naming IK6R_TOKEN")

    token = "check-docker-token-3f2a"
    result = compose_config(compose_file, dict(env, IK6R_TOKEN=token))
    if result.returncode != 0:
        print(result.stderr, file=sys.stderr)
        print("docker-compose config rejects docker/docker-compose.yml", file=sys.stderr)
        return 1
    config = yaml.safe_load(result.stdout)
    services = config.get("services", {})
    mock, server = services.get("mockboard"), services.get("server")
    if not mock or not server:
        return print(f"services mockboard and server expected, found {sorted(services)}", file=sys.stderr) or 1

    def argv(service):
        command = service.get("command", [])
        return command if isinstance(command, list) else command.split()

    def flag(args, name):
        return args[args.index(name) + 1] if name in args[:-1] else None

    m, s = argv(mock), argv(server)
    if flag(m, "--listen") != "tcp://0.0.0.0:5555":
        problems.append(f"mockboard should listen on tcp://0.0.0.0:5555: {m}")
    if not mock.get("healthcheck", {}).get("test"):
        problems.append("mockboard has no healthcheck (the server's depends_on waits for it)")
    if flag(s, "--serial") != "tcp://mockboard:5555":
        problems.append(f"server should use --serial tcp://mockboard:5555: {s}")
    if flag(s, "--bind") != "0.0.0.0":
        problems.append(f"server should --bind 0.0.0.0 inside its container: {s}")
    if flag(s, "--token") != token or server.get("environment", {}).get("IK6R_TOKEN") != token:
        problems.append("server's --token and its IK6R_TOKEN (for the health check) must come from the environment")
    ports = server.get("ports", [])
    if not ports:
        problems.append("server publishes no port")
    for p in ports:
        text = p if isinstance(p, str) else f"{p.get('host_ip', '')}:{p.get('published')}:{p.get('target')}"
        if not text.startswith("127.0.0.1:"):
            problems.append(f"server port {text} is not published on 127.0.0.1 only")
    if server.get("depends_on", {}).get("mockboard", {}).get("condition") != "service_healthy":
        problems.append("server must depend on mockboard with condition service_healthy")
    for name, service in (("mockboard", mock), ("server", server)):
        build = service.get("build", {})
        context = build.get("context", "") if isinstance(build, dict) else build
        if os.path.realpath(context) != os.path.realpath(ROOT) or build.get("dockerfile") != "docker/Dockerfile":
            problems.append(f"{name} should build docker/Dockerfile from the repository root: {build}")

    return report("docker/docker-compose.yml", problems,
                  "docker-compose config accepts docker/docker-compose.yml and it is wired as documented")


def main():
    commands = {"dockerfile": cmd_dockerfile, "compose": cmd_compose, "self-test": cmd_self_test}
    if len(sys.argv) != 2 or sys.argv[1] not in commands:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        return commands[sys.argv[1]]()
    except (OSError, ValueError, subprocess.SubprocessError) as e:
        print(f"check_docker: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
