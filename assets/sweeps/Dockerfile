# The image the Kubernetes manifests run (docs/SWEEPS.md): the binary at /habitbot/habitbot with
# assets/ and maps/ beside it, where the experiments' relative paths lead. From the
# repository's top folder:
#
#     docker build -f assets/sweeps/Dockerfile -t habitbot:latest .
#
# then push it where the cluster pulls from (or, on kind, `kind load docker-image habitbot:latest`).
# (Dockerfile.dockerignore beside it keeps target/ and out/ out of the build's context.)
# Every pod runs this one binary: shards merge only when one binary made them all.
FROM rust:1.95-trixie AS build
WORKDIR /src
COPY Cargo.toml Cargo.lock ./
COPY src src
COPY benches benches
# The figures' font is built into the binary.
COPY assets/fonts assets/fonts
RUN cargo build --release --locked --bin habitbot

# The binary needs only the C library, libm and libgcc_s: the Debian it was built on, slim.
FROM debian:trixie-slim
WORKDIR /habitbot
COPY --from=build /src/target/release/habitbot habitbot
COPY assets assets
COPY maps maps
