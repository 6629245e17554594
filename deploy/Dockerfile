# The radiosity command in a Debian 12 image.
#   docker build -f deploy/Dockerfile -t radiosity .
#   docker run --rm -v "$PWD:/data" radiosity bake /data/scene.gltf --out /data/out
# Not built in CI: no Docker engine runs there (see deploy/README.md).
FROM debian:12

ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /src
COPY . /src
RUN rm -rf /src/build /src/build-* /src/out /src/tests/tools/node_modules \
 && bash scripts/install-deps.sh \
 && bash scripts/build.sh -DRADIOSITY_BENCHMARKS=OFF -DRADIOSITY_TESTS=OFF \
 && cmake --install build --prefix /usr/local \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /data
ENTRYPOINT ["radiosity"]
CMD ["--help"]
