#!/bin/sh
# A small certificate authority for a lab and one certificate per machine, for mutual TLS
# (deploy/zenoh/router-mtls.json5 and client-mtls.json5). Each machine's certificate carries its
# name as the common name (CN); the router's access rules grant rights by that name.
#
#   deploy/tls/make-lab-certs.sh OUT_DIR ROUTER_NAME HOST [HOST...]
#   deploy/tls/make-lab-certs.sh lab-certs router.lab.example armband-laptop gpu-box robot-pc
#
# OUT_DIR gets ca.crt (give it to every machine), ca.key (keep it offline: it signs new
# machines), ROUTER_NAME.crt/.key (the router; its name must be how the clients reach it) and
# HOST.crt/.key per machine (copy each to its machine only). Run again with an existing OUT_DIR
# to add machines signed by the same CA. Needs openssl.
set -eu

if [ "$#" -lt 3 ]; then
    echo "usage: $0 OUT_DIR ROUTER_NAME HOST [HOST...]" >&2
    exit 2
fi
out=$1
router=$2
shift 2
days=${DAYS:-825}
command -v openssl >/dev/null || { echo "error: openssl is not installed" >&2; exit 1; }
mkdir -p "$out"
umask 077

if [ ! -f "$out/ca.key" ]; then
    openssl req -x509 -newkey rsa:2048 -nodes -keyout "$out/ca.key" -out "$out/ca.crt" \
        -days "$days" -subj "/CN=teleop lab CA" \
        -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign" \
        2>/dev/null
    echo "made the lab CA: $out/ca.crt"
fi

sign() {  # name usage
    name=$1
    case "$name" in
        *[!A-Za-z0-9._-]*|"") echo "error: '$name' is not a host name" >&2; exit 2 ;;
    esac
    openssl req -newkey rsa:2048 -nodes -keyout "$out/$name.key" -out "$out/$name.csr" \
        -subj "/CN=$name" 2>/dev/null
    printf "subjectAltName=DNS:%s\nextendedKeyUsage=%s\nbasicConstraints=CA:FALSE\n" \
        "$name" "$2" > "$out/$name.ext"
    openssl x509 -req -in "$out/$name.csr" -CA "$out/ca.crt" -CAkey "$out/ca.key" \
        -CAcreateserial -out "$out/$name.crt" -days "$days" -extfile "$out/$name.ext" 2>/dev/null
    rm -f "$out/$name.csr" "$out/$name.ext"
    echo "made $out/$name.crt (CN=$name) and its key"
}

sign "$router" serverAuth,clientAuth
for host in "$@"; do
    sign "$host" clientAuth
done
chmod 644 "$out"/*.crt
