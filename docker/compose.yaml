# fieldtune with Docker Compose, from the repository root:
#   docker compose -f docker/compose.yaml up -d --build
#   docker compose -f docker/compose.yaml logs fieldtune     (the admin token of the first start)
# The data (database, tokens, backups) is in the named volume fieldtune-data, mounted at /data.
name: fieldtune
services:
  fieldtune:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: fieldtune:latest
    ports:
      - "8080:8080"
    volumes:
      - fieldtune-data:/data
    restart: unless-stopped
    stop_signal: SIGTERM
    stop_grace_period: 30s  # a graceful stop finishes the queued writes
    healthcheck:
      test: ["CMD", "fieldtune", "healthcheck", "--url", "http://127.0.0.1:8080/api/v1/health"]
      interval: 30s
      timeout: 5s
      retries: 3
      start_period: 20s
volumes:
  fieldtune-data:
