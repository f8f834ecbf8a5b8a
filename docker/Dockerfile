# motorgear service image: build in a Rust image, run as a non-root user on a slim base.
#   docker build -f docker/Dockerfile -t motorgear .
#   docker run -p 8080:8080 -v motorgear-data:/data -e MOTORGEAR_TOKENS="write:...,read:..." motorgear
# The server refuses a non-loopback bind without tokens, so MOTORGEAR_TOKENS is required.

FROM rust:1.95-bookworm AS build
WORKDIR /src
# Dependencies first, in a layer of their own: it is rebuilt only when Cargo.toml or
# Cargo.lock change, not at every change of the sources. The placeholder sources (and the
# benches the manifest names) only let cargo resolve and compile the dependency graph.
COPY Cargo.toml Cargo.lock ./
COPY benches ./benches
RUN mkdir src && echo 'fn main() {}' > src/main.rs && touch src/lib.rs \
    && cargo build --release --locked --bin motorgear \
    && rm -rf src target/release/.fingerprint/motorgear-* target/release/deps/motorgear-* \
       target/release/deps/libmotorgear-*
# Then the crate itself: its sources and the files it embeds at compile time.
COPY src ./src
COPY migrations ./migrations
COPY assets ./assets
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
# The image has no curl: the binary checks its own /healthz.
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
    CMD ["/usr/local/bin/motorgear", "healthcheck", "--url", "http://127.0.0.1:8080"]
ENTRYPOINT ["/usr/local/bin/motorgear"]
CMD ["serve", "--listen", "0.0.0.0:8080"]
