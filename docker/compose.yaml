# docker compose -f docker/compose.yaml up --build
#   one `motorgear serve` with its embedded SQLite store (the default).
# docker compose -f docker/compose.yaml --profile postgres up --build api worker-1 worker-2
#   PostgreSQL, one API process (port 8081) and two worker processes, each with its own
#   data directory (scratch only: uploads, spectra and series live in the database).
# Set MOTORGEAR_TOKENS in the environment or an .env file, e.g.
#   MOTORGEAR_TOKENS="write:change-me-writer,read:change-me-reader"
# and, for the postgres profile, POSTGRES_PASSWORD.
services:
  motorgear:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "8080:8080"
    environment:
      MOTORGEAR_TOKENS: ${MOTORGEAR_TOKENS:?set MOTORGEAR_TOKENS to write:SECRET,read:SECRET}
      RUST_LOG: info
    volumes:
      - motorgear-data:/data
    stop_grace_period: 40s
    restart: unless-stopped

  postgres:
    profiles: ["postgres"]
    image: postgres:15
    environment:
      POSTGRES_USER: motorgear
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}
      POSTGRES_DB: motorgear
    volumes:
      - motorgear-pg:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "motorgear", "-d", "motorgear"]
      interval: 5s
      timeout: 3s
      retries: 10
    restart: unless-stopped

  api:
    profiles: ["postgres"]
    build:
      context: ..
      dockerfile: docker/Dockerfile
    command: ["serve", "--listen", "0.0.0.0:8080", "--role", "api"]
    ports:
      - "8081:8080"
    environment: &pg-env
      MOTORGEAR_TOKENS: ${MOTORGEAR_TOKENS:?set MOTORGEAR_TOKENS to write:SECRET,read:SECRET}
      MOTORGEAR_DATABASE_URL: postgres://motorgear:${POSTGRES_PASSWORD}@postgres:5432/motorgear
      RUST_LOG: info
    depends_on:
      postgres:
        condition: service_healthy
    stop_grace_period: 40s
    restart: unless-stopped

  worker-1:
    profiles: ["postgres"]
    build:
      context: ..
      dockerfile: docker/Dockerfile
    command: ["serve", "--listen", "0.0.0.0:8080", "--role", "worker"]
    environment: *pg-env
    depends_on:
      postgres:
        condition: service_healthy
    stop_grace_period: 40s
    restart: unless-stopped

  worker-2:
    profiles: ["postgres"]
    build:
      context: ..
      dockerfile: docker/Dockerfile
    command: ["serve", "--listen", "0.0.0.0:8080", "--role", "worker"]
    environment: *pg-env
    depends_on:
      postgres:
        condition: service_healthy
    stop_grace_period: 40s
    restart: unless-stopped

volumes:
  motorgear-data:
  motorgear-pg:
