# fieldtune in a container: a build stage that installs and builds exactly as `make build` does (the same scripts
# and the same cmake preset; tests/deploy/dockerfile_check.py keeps the two in step), and a slim runtime stage with
# only the shared libraries the binary loads (the `runtime` set of the same scripts/install-deps.sh).
#   docker build -f docker/Dockerfile -t fieldtune .        (from the repository root)
#   docker run -p 8080:8080 -v fieldtune-data:/data fieldtune
# The admin token is printed on the first start (docker logs) and kept in /data/tokens.txt.

FROM debian:12 AS build
WORKDIR /src
# `make deps`: the Debian packages (as root, no sudo needed), then the pinned npm packages of web/ and tests/browser/.
COPY scripts/ scripts/
RUN bash scripts/install-deps.sh test
COPY web/package.json web/package-lock.json web/
COPY tests/browser/package.json tests/browser/package-lock.json tests/browser/
RUN bash scripts/install-web.sh
# `make build`: the release preset (binary, tests and benchmarks, as `make test` would build them).
COPY . .
RUN cmake --preset release
RUN cmake --build --preset release

FROM debian:12-slim AS runtime
COPY scripts/install-deps.sh /usr/local/share/fieldtune/install-deps.sh
RUN bash /usr/local/share/fieldtune/install-deps.sh runtime && rm -rf /var/lib/apt/lists/*
RUN useradd --system --uid 10001 --user-group --home-dir /data --no-create-home --shell /usr/sbin/nologin fieldtune \
 && mkdir -p /data && chown fieldtune:fieldtune /data
COPY --from=build /src/build/release/server/fieldtune /usr/local/bin/fieldtune
COPY --from=build /src/web /usr/share/fieldtune/web
USER fieldtune
WORKDIR /data
# The database, its -wal/-shm, tokens.txt and backups/ (POST /api/v1/admin/backup) live here.
VOLUME /data
EXPOSE 8080
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
  CMD ["fieldtune", "healthcheck", "--url", "http://127.0.0.1:8080/api/v1/health"]
CMD ["fieldtune", "serve", "--db", "/data/fieldtune.db", "--bind", "0.0.0.0", "--port", "8080", \
     "--tokens", "/data/tokens.txt", "--backup-dir", "/data/backups", "--web", "/usr/share/fieldtune/web"]
