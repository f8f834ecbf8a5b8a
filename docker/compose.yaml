# docker compose -f docker/compose.yaml up --build
# Set MOTORGEAR_TOKENS in the environment or an .env file, e.g.
#   MOTORGEAR_TOKENS="write:change-me-writer,read:change-me-reader"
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
volumes:
  motorgear-data:
