# The image of the Kubernetes jobs (deploy/k8s/): the comanip binary and the
# repository's studies and deploy scripts.
#   docker build -f deploy/Dockerfile -t comanip:latest .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked --bin comanip

FROM debian:bookworm-slim
COPY --from=build /src/target/release/comanip /usr/local/bin/comanip
COPY scenarios/studies /usr/local/share/comanip/scenarios/studies
COPY deploy /usr/local/share/comanip/deploy
ENTRYPOINT []
