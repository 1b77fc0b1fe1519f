#!/bin/sh
# The Debian package as an operator installs it: builds it with CPack from the build directory,
# checks that the unit, the binaries and the configuration agree on their paths, and runs
# `systemd-analyze verify` on the unit inside the unpacked package (plus the host's own units,
# which verify needs for the targets the unit names). Then removes motld from the unpacked tree
# and checks that verify refuses it, so the check can fail.
#
# usage: package_test.sh BUILD_DIR PREFIX SYSCONFDIR
set -eu
build=$1 prefix=$2 sysconfdir=$3
work=$(mktemp -d "${TMPDIR:-/tmp}/motl-package-XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "package_test: FAIL: $*" >&2; exit 1; }

(cd "$build" && cpack -G DEB -B "$work/out" >"$work/cpack.log" 2>&1) || { cat "$work/cpack.log" >&2; fail "cpack"; }
deb=$(ls "$work"/out/motl_*.deb) || fail "no .deb produced"
dpkg-deb -c "$deb" | awk '{print $6}' | sed 's|^\./|/|' >"$work/files"
for path in "$prefix/bin/motld" "$prefix/bin/motl" "$prefix/libexec/motl/motl-train" "$prefix/lib/systemd/system/motld.service" \
            "$prefix/lib/sysctl.d/90-motl-udp.conf" "$sysconfdir/motl/motld.yaml" \
            "$prefix/share/motl/scenes/atrium.yaml" "$prefix/share/motl/legs/utm30lx.model" \
            "$prefix/share/motl/upper_body/xtion.template" "$prefix/lib/modules-load.d/motl.conf" \
            "$prefix/share/doc/motl/README.md"; do
  grep -qx "$path" "$work/files" || fail "$path is not in the package"
done
dpkg-deb -f "$deb" Depends | grep -q libsvm || fail "Depends lacks the shared libraries: $(dpkg-deb -f "$deb" Depends)"
dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles | grep -qx "$sysconfdir/motl/motld.yaml" ||
  fail "the configuration is not a conffile"

root="$work/root"
dpkg-deb -x "$deb" "$root"
unit="$root$prefix/lib/systemd/system/motld.service"
grep -q "^ExecStart=$prefix/bin/motld " "$unit" || fail "ExecStart does not name $prefix/bin/motld: $(grep ExecStart "$unit")"
if [ "$sysconfdir" = /etc ]; then
  grep -q '^ConfigurationDirectory=motl$' "$unit" && grep -q 'CONFIGURATION_DIRECTORY}/motld.yaml' "$unit" ||
    fail "the unit does not read /etc/motl/motld.yaml"
else
  grep -q -- "--config $sysconfdir/motl/motld.yaml" "$unit" || fail "the unit does not read $sysconfdir/motl/motld.yaml"
fi
grep -q '^RestartPreventExitStatus=2$' "$unit" || fail "a configuration error (exit 2) would restart in a loop"
# The sensors' devices get through DevicePolicy=closed, and the dynamic user may open the serial port.
grep -q '^DeviceAllow=char-ttyACM rw$' "$unit" || fail "the Hokuyo's /dev/ttyACM* is not allowed"
grep -q '^DeviceAllow=char-usb_device rw$' "$unit" || fail "the Xtion's USB device nodes are not allowed"
grep -q '^SupplementaryGroups=dialout$' "$unit" || fail "the service cannot open the Hokuyo's serial port (group dialout)"
grep -qx 'cdc_acm' "$root$prefix/lib/modules-load.d/motl.conf" || fail "cdc_acm is not loaded at boot (char-ttyACM unresolved)"

# verify resolves the targets and mounts the unit depends on inside --root: give it the host's.
mkdir -p "$root/usr/lib/systemd/system"
cp -an /lib/systemd/system/. "$root/usr/lib/systemd/system/" 2>/dev/null || true
# ... and the host's kill, which the unit's ExecReload runs.
mkdir -p "$root/bin" && cp -L /bin/kill "$root/bin/kill"
systemd-analyze verify --root="$root" "$prefix/lib/systemd/system/motld.service" >"$work/verify.log" 2>&1 ||
  { cat "$work/verify.log" >&2; fail "systemd-analyze verify"; }
echo "package_test: $(basename "$deb"): $(wc -l <"$work/files") paths, unit verified"
systemd-analyze security --offline=true --root="$root" motld.service 2>/dev/null | tail -1 || true

rm "$root$prefix/bin/motld"
if systemd-analyze verify --root="$root" "$prefix/lib/systemd/system/motld.service" >/dev/null 2>&1; then
  fail "verify accepted a unit whose ExecStart does not exist: the check cannot fail"
fi
echo "package_test: OK"
