#!/usr/bin/env bash
# Command-line contract of `quadpatch`: output shapes, exit codes, files written.
# Usage: tests/cli/run.sh BIN_DIR
set -uo pipefail
bin="${1:-build/bin}/quadpatch"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
source "$(dirname "$0")/../lib/check.sh"

"$bin" 3 5 2 4 --obj "$tmp/a.obj" --svg "$tmp/a.svg" >"$tmp/out.json" 2>"$tmp/err"
check "exit 0 on valid input" test $? -eq 0
check "sides echoed" test "$(jq -c .sides "$tmp/out.json")" = "[3,5,2,4]"
check "pattern 4_1 chosen" test "$(jq -r .pattern.key "$tmp/out.json")" = "4_1"
check "every face a quad" test "$(jq '[.mesh.faces[] | length] | unique' -c "$tmp/out.json")" = "[4]"
check "side lengths as requested" test "$(jq -c '[.mesh.sides[] | length - 1]' "$tmp/out.json")" = "[3,5,2,4]"
check "three components per vertex" test "$(jq -c '[.mesh.vertices[] | length] | unique' "$tmp/out.json")" = "[3]"
check "singularities match the pattern" test \
  "$(jq '.singularities | length' "$tmp/out.json")" = "$(jq .pattern.irregular_vertices "$tmp/out.json")"
check "obj vertex count" test "$(grep -c '^v ' "$tmp/a.obj")" = "$(jq '.mesh.vertices | length' "$tmp/out.json")"
check "obj face count" test "$(grep -c '^f ' "$tmp/a.obj")" = "$(jq '.mesh.faces | length' "$tmp/out.json")"
check "svg written" grep -q '<svg' "$tmp/a.svg"

"$bin" 3 5 2 3 >"$tmp/out" 2>"$tmp/err"
check "odd total exits 2" test $? -eq 2
check "odd total error on stderr" test "$(jq -r .error.code "$tmp/err")" = "odd_total"
check "nothing on stdout for an error" test ! -s "$tmp/out"
"$bin" 1 1 >/dev/null 2>"$tmp/err"
check "too_few_edges" test "$(jq -r .error.code "$tmp/err")" = "too_few_edges"
"$bin" 2 0 2 >/dev/null 2>"$tmp/err"
check "side_too_small" test "$(jq -r .error.code "$tmp/err")" = "side_too_small"
"$bin" 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 1 >/dev/null 2>"$tmp/err"
check "unsupported_sides" test "$(jq -r .error.code "$tmp/err")" = "unsupported_sides"
"$bin" 3 x 2 >/dev/null 2>"$tmp/err"
check "non-numeric side is invalid_field" test "$(jq -r .error.code "$tmp/err")" = "invalid_field"
"$bin" --max-total 10 6 6 >/dev/null 2>"$tmp/err"
check "too_large with a cap" test "$(jq -r .error.code "$tmp/err")" = "too_large"

printf '3 5 2 4\n1 1\n\n4,4,4,4\n3 x\n' | "$bin" batch >"$tmp/batch" 2>/dev/null
check "batch exits 2 when a line failed" test $? -eq 2
check "batch one line per input" test "$(wc -l <"$tmp/batch")" -eq 4
check "batch keeps order" test "$(jq -sc '[.[] | .pattern.key // .error.code]' "$tmp/batch")" = \
  '["4_1","too_few_edges","4_0","invalid_field"]'

"$bin" alternatives 3 5 2 4 >"$tmp/alt" 2>/dev/null
check "alternatives listed" test "$(jq '.alternatives | length' "$tmp/alt")" -ge 1

echo '{"sides":[8,6,4,10]}' | "$bin" quadrangulate >"$tmp/q" 2>/dev/null
check "quadrangulate from stdin" test "$(jq -c .sides "$tmp/q")" = "[8,6,4,10]"
pattern=$(jq -c '.pattern | {id, permutation, variables}' "$tmp/q")
var=$(jq -r '.pattern.variables | keys[0]' "$tmp/q")
echo "{\"sides\":[8,6,4,10],\"pattern\":$pattern,\"variable\":\"$var\",\"direction\":\"increase\"}" | "$bin" adjust >"$tmp/adj" 2>"$tmp/err"
code=$?
check "adjust answers a result or adjustment_infeasible" test $code -eq 0 -o "$(jq -r .error.code "$tmp/err" 2>/dev/null)" = "adjustment_infeasible"
echo 'not json' | "$bin" transfer >/dev/null 2>"$tmp/err"
check "transfer with a bad body: malformed_json" test "$(jq -r .error.code "$tmp/err")" = "malformed_json"

# A loop on stdin: the corners are chosen (four of the octagon's eight), or given.
octagon=$(python3 -c 'import math
for k in range(8):
    a, b = 2 * math.pi * k / 8, 2 * math.pi * (k + 1) / 8
    for j in range(2):
        t = j / 2
        print(math.cos(a) + (math.cos(b) - math.cos(a)) * t, math.sin(a) + (math.sin(b) - math.sin(a)) * t)')
echo "$octagon" | "$bin" loop --svg "$tmp/loop.svg" >"$tmp/loop.json" 2>"$tmp/err"
check "loop exit 0" test $? -eq 0
check "loop gets four corners" test "$(jq -c '[(.loop.corners | length), .sides]' "$tmp/loop.json")" = '[4,[4,4,4,4]]'
check "loop svg written" grep -q '<svg' "$tmp/loop.svg"
echo "$octagon" | "$bin" loop --corners 0,4,8 >"$tmp/loop.json" 2>/dev/null
check "loop --corners kept" test "$(jq -c .loop.corners "$tmp/loop.json")" = '[0,4,8]'
echo "$octagon" | "$bin" loop --num-sides 5,6 >"$tmp/loop.json" 2>/dev/null
check "loop --num-sides" test "$(jq '.loop.corners | length >= 5' "$tmp/loop.json")" = true
echo "$octagon" | python3 -c 'import sys, json; print(json.dumps([[float(v) for v in l.split()] for l in sys.stdin]))' \
  | "$bin" loop >"$tmp/loop.json" 2>/dev/null
check "loop as a JSON array" test "$(jq '.loop.corners | length' "$tmp/loop.json")" = 4
printf '0 0\n1 0\nx 1\n' | "$bin" loop >/dev/null 2>"$tmp/err"
check "loop with a bad line: invalid_field" test "$(jq -r .error.code "$tmp/err")" = "invalid_field"
printf '0 0\n1 0\n1 1\n' | "$bin" loop >/dev/null 2>"$tmp/err"
check "odd loop: odd_total" test "$(jq -r .error.code "$tmp/err")" = "odd_total"
printf '0 0\n1 0\n1 1\n' | "$bin" loop --odd triangle >"$tmp/loop.json" 2>/dev/null
check "odd loop with --odd triangle" test "$(jq '.triangles | length' "$tmp/loop.json")" = 1

# Beyond six sides: one welded mesh from a decomposition into catalogue sub-patches.
"$bin" 3 5 2 4 6 3 1 >"$tmp/seven.json" 2>/dev/null
check "seven sides exit 0" test $? -eq 0
check "seven sides: pattern key decomposition" test "$(jq -r .pattern.key "$tmp/seven.json")" = "decomposition"
check "seven sides: side lengths as requested" test "$(jq -c '[.mesh.sides[] | length - 1]' "$tmp/seven.json")" = "[3,5,2,4,6,3,1]"
check "seven sides: every face a quad" test "$(jq -c '[.mesh.faces[] | length] | unique' "$tmp/seven.json")" = "[4]"
check "seven sides: sub-patches of at most six sides" test "$(jq '[.decomposition[].sides | length] | max' "$tmp/seven.json")" -le 6
check "seven sides: singularities counted" test \
  "$(jq '.singularities | length' "$tmp/seven.json")" = "$(jq .pattern.irregular_vertices "$tmp/seven.json")"
"$bin" alternatives 3 5 2 4 6 3 1 >"$tmp/seven_alt.json" 2>/dev/null
check "seven sides: alternatives are decompositions" test \
  "$(jq -c '[.alternatives[].key] | unique' "$tmp/seven_alt.json")" = '["decomposition"]'
check "seven sides: the plain fan is listed" test "$(jq '[.alternatives[] | select(.plain)] | length' "$tmp/seven_alt.json")" -ge 1
echo '{"sides":[3,5,2,4,6,3,1],"pattern":{"id":0,"permutation":0,"variables":{}}}' | "$bin" quadrangulate >/dev/null 2>"$tmp/err"
check "seven sides: an explicit pattern is invalid_field" test "$(jq -r .error.code "$tmp/err")" = "invalid_field"
# Six sides where a decomposition beats every pattern: offered as a marked alternative, while
# the default stays the paper's pattern.
"$bin" 1 1 1 1 1 3 >"$tmp/six.json" 2>/dev/null
check "six sides: default stays a catalogue pattern" test "$(jq -r .pattern.key "$tmp/six.json" | cut -c1-2)" = "6_"
"$bin" alternatives 1 1 1 1 1 3 >"$tmp/six_alt.json" 2>/dev/null
check "six sides: a strictly better decomposition is listed" test "$(jq '([.alternatives[] | select(.key == "decomposition") | .irregular_vertices] | max) < ([.alternatives[] | select(.key != "decomposition") | .irregular_vertices] | min)' "$tmp/six_alt.json")" = "true"

# Layouts: every result carries one; {"sides", "layout"} rebuilds exactly that mesh.
"$bin" 4 4 4 4 4 4 4 4 >"$tmp/oct.json" 2>/dev/null
check "octagon: four valence-5 vertices" test "$(jq -c '[.singularities[].valence]' "$tmp/oct.json")" = "[5,5,5,5]"
check "octagon: layout is a decomposition" test "$(jq -r .layout.kind "$tmp/oct.json")" = "decomposition"
jq -c '{sides, layout}' "$tmp/oct.json" | "$bin" quadrangulate >"$tmp/oct2.json" 2>/dev/null
check "octagon: its layout rebuilds the same mesh" test \
  "$(jq -c .mesh "$tmp/oct.json" | md5sum)" = "$(jq -c .mesh "$tmp/oct2.json" | md5sum)"
"$bin" alternatives 3 5 2 4 6 3 1 >"$tmp/alt7.json" 2>/dev/null
jq -c '{sides: [3,5,2,4,6,3,1], layout: .alternatives[-1].layout}' "$tmp/alt7.json" | "$bin" quadrangulate >"$tmp/pick.json" 2>/dev/null
check "seven sides: the last alternative is pickable" test \
  "$(jq .alternatives[-1].faces "$tmp/alt7.json")" = "$(jq '.mesh.faces | length' "$tmp/pick.json")"
"$bin" 2 4 10 2 4 --prefer fewest_singularities >"$tmp/few.json" 2>/dev/null
check "--prefer fewest_singularities: fewer irregular vertices than 5_2" test "$(jq '.singularities | length' "$tmp/few.json")" -lt 5
"$bin" 2 4 10 2 4 --prefer best >/dev/null 2>"$tmp/err"
check "--prefer with an unknown value: invalid_field" test "$(jq -r .error.field "$tmp/err")" = "prefer"
# Odd loops: --odd triangle gives quads and one triangle; OBJ writes it with three vertices.
"$bin" 3 5 2 3 --odd triangle --obj "$tmp/odd.obj" >"$tmp/odd.json" 2>/dev/null
check "--odd triangle: exit 0" test $? -eq 0
check "--odd triangle: one 3-vertex face" test "$(jq '[.mesh.faces[] | select(length == 3)] | length' "$tmp/odd.json")" = "1"
check "--odd triangle: triangles names it" test "$(jq '.mesh.faces[.triangles[0]] | length' "$tmp/odd.json")" = "3"
check "--odd triangle: sides as asked" test "$(jq -c '[.mesh.sides[] | length - 1]' "$tmp/odd.json")" = "[3,5,2,3]"
check "--odd triangle: one f line with three vertices" test "$(grep -c '^f [0-9]* [0-9]* [0-9]*$' "$tmp/odd.obj")" = "1"
printf '3 5 2 3\n' | "$bin" batch --odd triangle >"$tmp/odd_batch.json" 2>/dev/null
check "--odd triangle: batch lines too" test "$(jq '.quality.triangles' "$tmp/odd_batch.json")" = "1"
"$bin" 3 5 2 3 --odd square >/dev/null 2>"$tmp/err"
check "--odd with another value is refused" test "$(jq -r .error.code "$tmp/err")" = "invalid_field"

# Geometry: the default boundary has equal edges on (8, 6, 4, 10); --geometry laplacian keeps
# the paper's square (corner 0 at 225 degrees); the flag reaches batch lines and JSON bodies
# (whose own field wins); --svg works for a JSON body.
"$bin" 8 6 4 10 >"$tmp/smooth.json" 2>/dev/null
"$bin" 8 6 4 10 --geometry laplacian >"$tmp/paper.json" 2>/dev/null
check "--geometry laplacian: exit 0" test $? -eq 0
corner0='.mesh.vertices[.mesh.corners[0]][0] * 1000000 | round'
check "--geometry laplacian: the regular square" test "$(jq "$corner0" "$tmp/paper.json")" = "-707107"
check "default geometry: not the square" test "$(jq "$corner0" "$tmp/smooth.json")" != "-707107"
check "default geometry: a quality block without folds" test "$(jq .quality.inverted_quads "$tmp/smooth.json")" = "0"
printf '8 6 4 10\n' | "$bin" batch --geometry laplacian >"$tmp/geo_batch.json" 2>/dev/null
check "--geometry: batch lines too" test "$(jq "$corner0" "$tmp/geo_batch.json")" = "-707107"
arrow='{"sides":[4,4,4,4,4],"boundary":{"corners":[[0,0,0],[2,0,0],[2,2,0],[1,0.6,0],[0,2,0]]}}'
echo "$arrow" | "$bin" quadrangulate --svg "$tmp/arrow.svg" >"$tmp/arrow.json" 2>/dev/null
check "quadrangulate --svg: written" grep -q '<svg' "$tmp/arrow.svg"
check "the arrow has no fold by default" test "$(jq .quality.inverted_quads "$tmp/arrow.json")" = "0"
echo "$arrow" | "$bin" quadrangulate --geometry laplacian >"$tmp/arrow_paper.json" 2>/dev/null
check "the arrow folds with --geometry laplacian" test "$(jq '.quality.inverted_quads > 0' "$tmp/arrow_paper.json")" = "true"
echo '{"sides":[8,6,4,10],"geometry":"smooth"}' | "$bin" quadrangulate --geometry laplacian >"$tmp/own.json" 2>/dev/null
check "a body's own geometry wins over the flag" test "$(jq "$corner0" "$tmp/own.json")" != "-707107"
"$bin" 8 6 4 10 --geometry fast >/dev/null 2>"$tmp/err"
check "--geometry with another value is refused" test "$(jq -r .error.code "$tmp/err")" = "invalid_field"
echo '{"sides":[4,4,4,4],"geometry":"fast"}' | "$bin" quadrangulate >/dev/null 2>"$tmp/err"
check "a body's other geometry is a 400 invalid_field" test "$(jq -r .error.field "$tmp/err")" = "geometry"

# --ilp: GLPK for every program gives the same answers as the exact solver first (the default).
for a in 1 4 7 11; do for b in 2 5 9; do for rest in "" "6" "3 8" "2 7 5"; do
  sum=$((a + b)); for r in $rest; do sum=$((sum + r)); done
  echo "$a $b $rest $((sum % 2 == 0 ? 2 : 3))"
done; done; done >"$tmp/ilp_inputs.txt"
"$bin" batch <"$tmp/ilp_inputs.txt" >"$tmp/ilp_exact.json" 2>/dev/null
"$bin" batch --ilp glpk <"$tmp/ilp_inputs.txt" >"$tmp/ilp_glpk.json" 2>/dev/null
check "--ilp glpk: every batch answer as by default" cmp -s "$tmp/ilp_exact.json" "$tmp/ilp_glpk.json"
check "--ilp glpk: the batch answered every line" test "$(grep -c '"mesh"' "$tmp/ilp_glpk.json")" = "48"
# --threads: a batch filled on one thread or several gives the same lines in input order.
"$bin" batch --threads 1 <"$tmp/ilp_inputs.txt" >"$tmp/batch_t1.json" 2>/dev/null
"$bin" batch --threads 3 <"$tmp/ilp_inputs.txt" >"$tmp/batch_t3.json" 2>/dev/null
check "--threads 3: the batch's lines as with one thread" cmp -s "$tmp/batch_t1.json" "$tmp/batch_t3.json"
check "--threads 1: the batch's lines as by default" cmp -s "$tmp/batch_t1.json" "$tmp/ilp_exact.json"
"$bin" batch --threads 0 </dev/null >/dev/null 2>"$tmp/err"
check "--threads 0 is refused" test "$(jq -r .error.code "$tmp/err")" = "invalid_field"
"$bin" 8 6 4 10 --ilp cplex >/dev/null 2>"$tmp/err"
check "--ilp with another value is refused" test "$(jq -r .error.code "$tmp/err")" = "invalid_field"

finish
