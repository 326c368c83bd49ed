#!/usr/bin/env bash
# check_layering.sh SOURCE_DIR PARALLAX_CLI: the architecture rules that the compiler cannot enforce alone.
set -euo pipefail
src=$1 cli=$2
status=0
bad=$(grep -rnE '#include\s*[<"](Q[A-Za-z]+|vtk[A-Za-z]+|QVTK[A-Za-z]*)(\.h)?[>"]' "$src/core" || true)
if [ -n "$bad" ]; then echo "core/ includes Qt or VTK:"; echo "$bad"; status=1; fi
bad=$(grep -rnE '#include\s*"(ui|app)/' "$src/core" || true)
if [ -n "$bad" ]; then echo "core/ includes ui/ or app/:"; echo "$bad"; status=1; fi
bad=$(grep -rlE '#include\s*<pcl/' "$src/core" | grep -v "^$src/core/cloud/" || true)
if [ -n "$bad" ]; then echo "PCL included outside core/cloud:"; echo "$bad"; status=1; fi
needed=$(readelf -d "$cli" | grep NEEDED || true)
if echo "$needed" | grep -qE 'libQt5|libvtk|libpcl'; then echo "parallax-cli links Qt, VTK or PCL:"; echo "$needed"; status=1; fi
[ $status -eq 0 ] && echo "layering ok"
exit $status
