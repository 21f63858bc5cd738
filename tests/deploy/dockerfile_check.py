"""Deployment check without a Docker engine: docker/Dockerfile installs and builds with the same scripts and commands
as the Makefile's `deps` and `build` recipes (which the README's `make run` / `make test` run), its runtime stage
installs the `runtime` set of the same scripts/install-deps.sh and that set covers every shared library the built
binary loads (ldd + dpkg -S), it runs as a non-root user with a /data volume and a HEALTHCHECK on /api/v1/health
(whose command is tried against a real server), and docker/compose.yaml builds that Dockerfile.

Usage: dockerfile_check.py --binary PATH/fieldtune --root REPOSITORY
"""
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "api"))
from fieldtune_server import Server, run_unittests  # noqa: E402

ARGS = None
HEALTH_PATH = "/api/v1/health"
DATA_VOLUME = "/data"


def read(*parts):
    with open(os.path.join(ARGS.root, *parts), encoding="utf-8") as f:
        return f.read()


def dockerfile_stages(text):
    """[(name, base, [(INSTRUCTION, argument text)])] with continuation lines joined and comments dropped."""
    logical, current = [], ""
    for line in text.splitlines():
        if not current and (not line.strip() or line.lstrip().startswith("#")):
            continue
        if line.rstrip().endswith("\\"):
            current += line.rstrip()[:-1] + " "
            continue
        logical.append(current + line)
        current = ""
    stages = []
    for line in logical:
        instruction, _, rest = line.strip().partition(" ")
        instruction, rest = instruction.upper(), rest.strip()
        if instruction == "FROM":
            m = re.match(r"^(\S+)(?:\s+AS\s+(\S+))?$", rest, re.IGNORECASE)
            stages.append((m.group(2) or str(len(stages)), m.group(1), []))
        else:
            stages[-1][2].append((instruction, rest))
    return stages


def command_words(argument):
    """A RUN/CMD/HEALTHCHECK CMD argument as words: the JSON (exec) form or the shell form."""
    argument = argument.strip()
    if argument.startswith("["):
        return json.loads(argument)
    return shlex.split(argument)


def shell_commands(argument):
    """The commands of a shell-form RUN, split on &&, each normalised to single spaces."""
    return [" ".join(shlex.split(part)) for part in argument.split("&&")]


def make_recipe(makefile, target, variables):
    """The commands of `target`'s recipe, with @ dropped, output redirections removed, $(VAR) substituted."""
    lines = makefile.splitlines()
    start = next(i for i, l in enumerate(lines) if re.match(rf"^{re.escape(target)}\s*:", l))
    commands = []
    for line in lines[start + 1:]:
        if not line.startswith("\t"):
            break
        command = line.strip().lstrip("@")
        command = re.sub(r"\s*>\s*/dev/null\s*", " ", command).strip()
        for name, value in variables.items():
            command = command.replace(f"$({name})", value)
        commands.append(" ".join(command.split()))
    prerequisites = lines[start].split(":", 1)[1].split()
    return prerequisites, commands


def bash_array(script, name):
    m = re.search(rf"^{name}=\((.*?)^\)", script, re.MULTILINE | re.DOTALL)
    assert m, f"{name} not found in scripts/install-deps.sh"
    words = []
    for line in m.group(1).splitlines():
        words += line.split("#", 1)[0].split()
    return words


class DockerfileTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.stages = dockerfile_stages(read("docker", "Dockerfile"))
        cls.makefile = read("Makefile")
        preset = re.search(r"^PRESET\s*\?=\s*(\S+)", cls.makefile, re.MULTILINE).group(1)
        cls.variables = {"PRESET": preset}
        cls.install_deps = read("scripts", "install-deps.sh")
        cls.runtime_set = bash_array(cls.install_deps, "runtime_packages")
        cls.build_stage, cls.runtime_stage = cls.stages[0], cls.stages[-1]

    def instructions(self, stage, name):
        return [arg for instruction, arg in stage[2] if instruction == name]

    def test_two_stages_on_debian_12(self):
        print(f"  stages: {[(s[0], s[1]) for s in self.stages]}")
        self.assertEqual(len(self.stages), 2)
        self.assertIn(self.build_stage[1], ("debian:12", "debian:bookworm"))
        self.assertIn(self.runtime_stage[1], ("debian:12-slim", "debian:bookworm-slim"))

    def test_build_stage_runs_the_makefile_deps_and_build_recipes(self):
        deps_prereqs, deps = make_recipe(self.makefile, "deps", self.variables)
        build_prereqs, build = make_recipe(self.makefile, "build", self.variables)
        self.assertIn("deps", build_prereqs, "make build must install the dependencies first")
        expected = deps + build
        actual = [c for run in self.instructions(self.build_stage, "RUN") for c in shell_commands(run)]
        print(f"  Makefile deps + build: {expected}")
        print(f"  Dockerfile build RUNs: {actual}")
        self.assertEqual(actual, expected)
        self.assertIn("bash scripts/install-deps.sh test", expected)
        self.assertIn("bash scripts/install-web.sh", expected)
        self.assertIn(f"cmake --preset {self.variables['PRESET']}", expected)
        self.assertIn(f"cmake --build --preset {self.variables['PRESET']}", expected)

    def test_readme_commands_reach_the_same_recipes(self):
        readme = read("README.md")
        first_block = re.search(r"```sh\n(.*?)```", readme, re.DOTALL).group(1)
        commands = [l.split("#")[0].strip() for l in first_block.splitlines() if l.strip()]
        print(f"  README's first commands: {commands}")
        self.assertEqual(commands[:2], ["make run", "make test"])
        run_prereqs, _ = make_recipe(self.makefile, "run", self.variables)
        test_prereqs, test = make_recipe(self.makefile, "test", self.variables)
        self.assertIn("build", run_prereqs)
        self.assertTrue("build" in test_prereqs or any(re.search(r"\$\(MAKE\).*\bbuild\b", c) for c in test),
                        "make test must run make build")
        section = readme.split("## Run it in Docker", 1)
        self.assertEqual(len(section), 2, "README needs a 'Run it in Docker' section")
        self.assertIn("docker/compose.yaml", section[1])
        self.assertIn("docker/Dockerfile", section[1])

    def test_runtime_stage_installs_the_runtime_set_of_the_same_script(self):
        copies = [command_words(c) if c.startswith("[") else c.split() for c in
                  self.instructions(self.runtime_stage, "COPY")]
        script_dest = next(c[-1] for c in copies if c[0] == "scripts/install-deps.sh")
        runs = [c for run in self.instructions(self.runtime_stage, "RUN") for c in shell_commands(run)]
        print(f"  runtime RUNs: {runs}")
        self.assertIn(f"bash {script_dest} runtime", runs)
        self.assertIn('runtime) want=("${runtime_packages[@]}") ;;', self.install_deps)
        self.assertTrue(self.runtime_set)
        self.assertFalse({"g++", "cmake", "libsqlite3-dev"} & set(self.runtime_set), "no build tools at runtime")

    def test_runtime_set_covers_every_library_the_binary_loads(self):
        if not shutil.which("ldd") or not shutil.which("dpkg"):
            self.skipTest("ldd or dpkg missing")
        out = subprocess.run(["ldd", ARGS.binary], capture_output=True, text=True, check=True).stdout
        libraries = [m.group(1) for m in re.finditer(r"(/\S+) \(0x", out)]
        owners = {}
        for lib in libraries:
            candidates = [os.path.realpath(lib), lib]
            candidates += [p[4:] if p.startswith("/usr/") else "/usr" + p for p in list(candidates)]
            for path in candidates:
                found = subprocess.run(["dpkg", "-S", path], capture_output=True, text=True)
                if found.returncode == 0:
                    owners[lib] = found.stdout.split(":")[0].strip()
                    break
            self.assertIn(lib, owners, f"no Debian package owns {lib}")
        print(f"  {len(libraries)} libraries from {sorted(set(owners.values()))}")
        print(f"  runtime set: {self.runtime_set}")
        self.assertEqual(sorted(set(owners.values()) - set(self.runtime_set)), [], "missing from the runtime set")
        # Each name is a Debian 12 package: on a Debian 12 machine each is known to dpkg.
        with open("/etc/debian_version") as f:
            debian = f.read().strip()
        if debian.startswith("12"):
            for pkg in self.runtime_set:
                known = subprocess.run(["dpkg-query", "-W", "-f=${Status}", pkg], capture_output=True, text=True)
                self.assertIn("install ok installed", known.stdout, f"{pkg} is not a Debian {debian} package here")

    def test_non_root_user_volume_port_and_command(self):
        stage = self.runtime_stage
        users = self.instructions(stage, "USER")
        self.assertTrue(users)
        user = users[-1].split(":")[0]
        print(f"  USER {user}, VOLUME {self.instructions(stage, 'VOLUME')}, EXPOSE {self.instructions(stage, 'EXPOSE')}")
        self.assertNotIn(user, ("root", "0"))
        self.assertTrue(any(c.startswith("useradd ") and c.split()[-1] == user
                            for run in self.instructions(stage, "RUN") for c in shell_commands(run)), "user created")
        self.assertIn(DATA_VOLUME, " ".join(self.instructions(stage, "VOLUME")).replace('"', " ").split())
        cmd = command_words(self.instructions(stage, "CMD")[-1])
        flags = {cmd[i]: cmd[i + 1] for i in range(2, len(cmd) - 1) if cmd[i].startswith("--")}
        print(f"  CMD {cmd}")
        self.assertEqual(cmd[:2], ["fieldtune", "serve"])
        self.assertTrue(flags["--db"].startswith(DATA_VOLUME + "/"))
        self.assertEqual(flags["--bind"], "0.0.0.0")
        self.assertEqual(self.instructions(stage, "EXPOSE"), [flags.get("--port", "8080")])
        copies = [c.split() for c in self.instructions(stage, "COPY") if c.startswith("--from=")]
        sources = {c[-1]: c[1] for c in copies}
        workdir = self.instructions(self.build_stage, "WORKDIR")[-1]
        presets = json.loads(read("CMakePresets.json"))
        binary_dir = next(p["binaryDir"] for p in presets["configurePresets"] if p["name"] == self.variables["PRESET"])
        self.assertEqual(sources["/usr/local/bin/fieldtune"],
                         binary_dir.replace("${sourceDir}", workdir) + "/server/fieldtune")
        self.assertEqual(sources[flags["--web"]], workdir + "/web")

    def test_healthcheck_targets_health_and_works(self):
        checks = self.instructions(self.runtime_stage, "HEALTHCHECK")
        self.assertEqual(len(checks), 1)
        words = command_words(checks[0].split(" CMD ", 1)[1])
        print(f"  HEALTHCHECK CMD {words}")
        self.assertEqual(words[:2], ["fieldtune", "healthcheck"])
        url = words[words.index("--url") + 1]
        self.assertTrue(url.endswith(HEALTH_PATH), url)
        server = Server(ARGS.binary).start()
        try:
            live = url.replace(":8080/", f":{server.port}/")
            up = subprocess.run([ARGS.binary, "healthcheck", "--url", live], capture_output=True, text=True)
            print(f"  healthcheck on a running server: exit {up.returncode} {up.stdout.strip()}")
            self.assertEqual(up.returncode, 0, up.stderr)
            wrong = subprocess.run([ARGS.binary, "healthcheck", "--url", live.replace(HEALTH_PATH, "/api/v1/nope")],
                                   capture_output=True, text=True)
            self.assertEqual(wrong.returncode, 1)
        finally:
            server.stop()
        down = subprocess.run([ARGS.binary, "healthcheck", "--url", live, "--timeout", "2"], capture_output=True,
                              text=True)
        print(f"  healthcheck after the server stopped: exit {down.returncode} {down.stderr.strip()}")
        self.assertEqual(down.returncode, 1)
        self.assertEqual(subprocess.run([ARGS.binary, "healthcheck", "--url", "ftp://x/"],
                                        capture_output=True).returncode, 2)

    def test_compose_builds_the_dockerfile_with_a_named_volume(self):
        text = read("docker", "compose.yaml")
        try:
            import yaml  # Debian python3-yaml
        except ImportError:
            self.skipTest("PyYAML missing")
        doc = yaml.safe_load(text)
        (name, service), = doc["services"].items()
        print(f"  compose service {name}: build {service['build']}, volumes {service['volumes']}")
        context = os.path.normpath(os.path.join(ARGS.root, "docker", service["build"]["context"]))
        self.assertEqual(context, os.path.normpath(ARGS.root))
        self.assertEqual(service["build"]["dockerfile"], "docker/Dockerfile")
        volume, target = service["volumes"][0].split(":")[:2]
        self.assertEqual(target, DATA_VOLUME)
        self.assertIn(volume, doc["volumes"])
        self.assertTrue(any(str(p).endswith(":8080") for p in service["ports"]))
        self.assertIn(service["restart"], ("always", "unless-stopped", "on-failure"))
        self.assertIn(HEALTH_PATH, " ".join(service["healthcheck"]["test"]))

    def test_dockerignore_keeps_host_builds_out_and_copied_files_in(self):
        patterns = [l.strip() for l in read(".dockerignore").splitlines() if l.strip() and not l.startswith("#")]
        self.assertIn("build/", patterns)
        self.assertIn("**/node_modules/", patterns)
        for copied in ("scripts/install-deps.sh", "web/package-lock.json", "tests/browser/package-lock.json"):
            self.assertTrue(os.path.isfile(os.path.join(ARGS.root, copied)), copied)
            self.assertFalse(any(copied.startswith(p.rstrip("/")) for p in patterns), copied)


if __name__ == "__main__":
    run_unittests(globals(), required=("root",))
