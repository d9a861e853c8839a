# Sourced by cluster_engines.sh and cluster_scaling.sh: the simulated pipe-rack stations both
# benchmarks ingest, one PTX file per station in "$dir" (the caller's temporary folder), listed in
# the array `files`. Needs $asbuilt, $dir, $stations and $grid.
"$asbuilt" simulate --scene pipe-rack --stations "$stations" --grid "$grid" -o "$dir/all.ptx" -q
awk -v d="$dir" 'BEGIN{n=-1} { if (left==0) { n++; f=sprintf("%s/scan%d.ptx", d, n); c=$1;
  getline r; print c > f; print r > f; left=8+c*r; next } print > f; left-- }' "$dir/all.ptx"
rm "$dir/all.ptx"
files=("$dir"/scan*.ptx)
