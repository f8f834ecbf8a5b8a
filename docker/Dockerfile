# motorgear service image: build in a Rust image, run as a non-root user on a slim base.
#   docker build -f docker/Dockerfile -t motorgear .
#   docker run -p 8080:8080 -v motorgear-data:/data -e MOTORGEAR_TOKENS="write:...,read:..." motorgear
# The server refuses a non-loopback bind without tokens, so MOTORGEAR_TOKENS is required.

FROM rust:1.95-bookworm AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src ./src
COPY migrations ./migrations
COPY benches ./benches
COPY openapi.yaml README.md ./
RUN cargo build --release --locked --bin motorgear

FROM debian:bookworm-slim
RUN useradd --system --uid 10001 --home-dir /data --shell /usr/sbin/nologin motorgear \
    && mkdir -p /data && chown motorgear /data
COPY --from=build /src/target/release/motorgear /usr/local/bin/motorgear
USER motorgear
ENV MOTORGEAR_DATA_DIR=/data
VOLUME ["/data"]
EXPOSE 8080
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/motorgear"]
CMD ["serve", "--listen", "0.0.0.0:8080"]
