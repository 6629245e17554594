#!/usr/bin/env bash
# deploy/nginx/radiosity.conf in front of a real `radiosity serve` on loopback: nginx (Debian's)
# as a non-root user with its own prefix and temp folders, TLS with a certificate made here.
# Through it: a job submitted and its status read over TLS, oversize headers refused (400, nginx's
# "Request Header Or Cookie Too Large"), and the connection limit per address refusing the
# N+1th request in flight with 429. Exits 77 without nginx or openssl (1 under CI=true).
#   nginx_proxy_test.sh RADIOSITY_BINARY SOURCE_DIR
set -euo pipefail
readonly radiosity="$1" source_dir="$2"
# shellcheck source=../skip.sh
source "$(dirname "${BASH_SOURCE[0]}")/../skip.sh"
readonly nginx="$(command -v nginx || echo /usr/sbin/nginx)"
[[ -x "$nginx" ]] || skip "nginx not installed (apt-get install nginx-light): cannot test deploy/nginx"
command -v openssl >/dev/null || skip "openssl not installed: cannot make the test's certificate"
command -v python3 >/dev/null || skip "python3 not installed"

readonly work="$(mktemp -d /tmp/radiosity-nginx.XXXXXX)"
server_pid="" nginx_started=""
cleanup() {
  [[ -n "$nginx_started" ]] && run_unprivileged "$nginx" -p "$work/nginx" -c "$work/nginx/nginx.conf" -e "$work/nginx/error.log" -s stop 2>/dev/null || true
  [[ -n "$server_pid" ]] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

# nginx runs as a user without privileges: as root, nobody (the folders are given to it).
run_unprivileged() {
  if [[ "$(id -u)" -eq 0 ]]; then setpriv --reuid=nobody --regid=nogroup --clear-groups "$@"; else "$@"; fi
}
free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# The server, on a free port, with a token.
head -c 24 /dev/urandom | base64 > "$work/token"
readonly token="$(cat "$work/token")"
"$radiosity" serve --data "$work/data" --listen 127.0.0.1:0 --token-file "$work/token" >"$work/server.out" 2>"$work/server.log" &
server_pid=$!
for _ in $(seq 100); do grep -q '^listening on' "$work/server.out" 2>/dev/null && break; sleep 0.1; done
readonly backend="$(sed -n 's|^listening on http://||p' "$work/server.out")"
[[ -n "$backend" ]] || { cat "$work/server.log" >&2; echo "FAIL: the server did not start" >&2; exit 1; }

# nginx: the deployed server block, its listen address, upstream and certificate rewritten for here.
mkdir -p "$work/nginx/tmp" "$work/nginx/tls"
openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost -addext subjectAltName=DNS:localhost \
  -keyout "$work/nginx/tls/key.pem" -out "$work/nginx/tls/cert.pem" 2>/dev/null
readonly port="$(free_port)"
sed -e "s|listen 443 ssl;|listen 127.0.0.1:$port ssl;|" -e "s|server 127.0.0.1:8080;|server $backend;|" \
    -e "s|/etc/radiosity/tls/|$work/nginx/tls/|" "$source_dir/deploy/nginx/radiosity.conf" > "$work/nginx/radiosity.conf"
grep -q "listen 127.0.0.1:$port ssl;" "$work/nginx/radiosity.conf" && grep -q "server $backend;" "$work/nginx/radiosity.conf" ||
  { echo "FAIL: deploy/nginx/radiosity.conf no longer has the listen or upstream lines the test rewrites" >&2; exit 1; }
cat > "$work/nginx/nginx.conf" <<CONF
daemon on;
worker_processes 1;
pid $work/nginx/nginx.pid;
error_log $work/nginx/error.log warn;
events { worker_connections 256; }
http {
  access_log off;
  client_body_temp_path $work/nginx/tmp/body;
  proxy_temp_path $work/nginx/tmp/proxy;
  fastcgi_temp_path $work/nginx/tmp/fastcgi;
  uwsgi_temp_path $work/nginx/tmp/uwsgi;
  scgi_temp_path $work/nginx/tmp/scgi;
  include $work/nginx/radiosity.conf;
}
CONF
[[ "$(id -u)" -eq 0 ]] && chown -R nobody:nogroup "$work/nginx" && chmod 755 "$work"
run_unprivileged "$nginx" -p "$work/nginx" -c "$work/nginx/nginx.conf" -e "$work/nginx/error.log" ||
  { cat "$work/nginx/error.log" >&2; echo "FAIL: nginx did not start" >&2; exit 1; }
nginx_started=1
readonly limit="$(sed -n 's/^ *limit_conn radiosity_per_address \([0-9]*\);/\1/p' "$work/nginx/radiosity.conf")"

python3 - "$port" "$token" "$work/nginx/tls/cert.pem" "$source_dir/tests/data/scenes/cornell_box.gltf" "$limit" <<'PY'
import json, socket, ssl, sys, time, uuid
port, token, cert, scene, limit = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
context = ssl.create_default_context(cafile=cert)
failures = []

def connect():
    raw = socket.create_connection(("127.0.0.1", port), timeout=10)
    return context.wrap_socket(raw, server_hostname="localhost")

def exchange(head, body=b""):
    with connect() as s:
        s.sendall(head.encode() + body)
        data = b""
        while chunk := s.recv(65536):
            data += chunk
    status = int(data.split(b" ", 2)[1])
    return status, data.split(b"\r\n\r\n", 1)[1]

def expect(what, got, want):
    print(("ok: " if got == want else "FAIL: ") + f"{what}: {got} (want {want})")
    if got != want:
        failures.append(what)

auth = f"Authorization: Bearer {token}\r\n"
boundary = uuid.uuid4().hex
body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"scene\"; filename=\"cornell_box.gltf\"\r\n"
        "Content-Type: model/gltf+json\r\n\r\n").encode() + open(scene, "rb").read() + f"\r\n--{boundary}--\r\n".encode()
status, answer = exchange(f"POST /v1/jobs HTTP/1.1\r\nHost: localhost\r\n{auth}Connection: close\r\n"
                          f"Content-Type: multipart/form-data; boundary={boundary}\r\nContent-Length: {len(body)}\r\n\r\n", body)
expect("a job submitted over TLS", status, 201)
job = json.loads(answer).get("id", "") if status == 201 else ""
status, answer = exchange(f"GET /v1/jobs/{job} HTTP/1.1\r\nHost: localhost\r\n{auth}Connection: close\r\n\r\n")
expect("its status read over TLS", (status, json.loads(answer).get("id") if status == 200 else None), (200, job))
status, _ = exchange(f"GET /v1/jobs HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n")
expect("no token through the proxy", status, 401)

status, _ = exchange(f"GET /healthz HTTP/1.1\r\nHost: localhost\r\nX-Big: {'a' * 9000}\r\nConnection: close\r\n\r\n")
expect("a 9000-byte header line", status, 400)
many = "".join(f"X-Line-{i}: {'b' * 7000}\r\n" for i in range(10))
status, _ = exchange(f"GET /healthz HTTP/1.1\r\nHost: localhost\r\n{many}Connection: close\r\n\r\n")
expect("70 kB of headers", status, 400)

# `limit` requests in flight (headers sent, bodies not), then one more from the same address.
held = []
for _ in range(limit):
    s = connect()
    s.sendall(f"POST /v1/jobs HTTP/1.1\r\nHost: localhost\r\n{auth}Content-Type: multipart/form-data; boundary=x\r\n"
              "Content-Length: 1000\r\n\r\n".encode())
    held.append(s)
time.sleep(0.5)
status, _ = exchange("GET /healthz HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n")
expect(f"request {limit + 1} in flight from one address", status, 429)
for s in held:
    s.close()
time.sleep(0.5)
status, _ = exchange("GET /healthz HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n")
expect("a request once they have gone", status, 200)
sys.exit(1 if failures else 0)
PY
