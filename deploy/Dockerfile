# The radiosity command in a Debian 12 image, run as a non-root user (uid 10001).
#   buildah bud --isolation chroot --storage-driver vfs -f deploy/Dockerfile -t radiosity .
#   docker build -f deploy/Dockerfile -t radiosity .
#   docker run --rm -v "$PWD:/data" radiosity bake /data/scene.gltf --out /data/out
#   docker run --rm -p 8080:8080 -v radiosity-data:/var/lib/radiosity -v "$PWD/token:/etc/radiosity/token:ro" \
#     radiosity serve --data /var/lib/radiosity --listen 0.0.0.0:8080 --token-file /etc/radiosity/token
# The packages of scripts/install-deps.sh --build-only (no test tools; three.js from npm for the
# viewer that `radiosity view` and GET /v1/jobs/{id}/view serve).
FROM debian:12

ENV DEBIAN_FRONTEND=noninteractive
# Behind a TLS-intercepting proxy npm needs its CA: mount the host's bundle for the build only,
#   buildah bud -v /etc/ssl/certs/ca-certificates.crt:/run/host-ca.crt:ro \
#     --build-arg NODE_EXTRA_CA_CERTS=/run/host-ca.crt ...
# Empty (the default), Node.js trusts its own roots. Build arguments are not kept in the image.
ARG NODE_EXTRA_CA_CERTS=
WORKDIR /src
COPY . /src
RUN rm -rf /src/build /src/build-* /src/out /src/tests/tools/node_modules /src/viewer/node_modules \
 && bash scripts/install-deps.sh --build-only \
 && bash scripts/build.sh -DRADIOSITY_BENCHMARKS=OFF -DRADIOSITY_TESTS=OFF \
 && cmake --install build --prefix /usr/local \
 && cd / && rm -rf /src /var/lib/apt/lists/* \
 && groupadd --system --gid 10001 radiosity \
 && useradd --system --uid 10001 --gid radiosity --home-dir /var/lib/radiosity --create-home radiosity

USER radiosity
WORKDIR /var/lib/radiosity
EXPOSE 8080
ENTRYPOINT ["radiosity"]
CMD ["--help"]
