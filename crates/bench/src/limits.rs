//! What limits each kind of row when it misses its target: one paragraph a kind, from the
//! profiles taken on this project's 2-core machine. `tools/bench --markdown` prints the
//! paragraph of every row this run missed (docs/benchmarks.md); keep them to what is true
//! of the code as it stands.

pub const WHOLE_PROCESS: &str = "texfrac's process renders a figure as its file says, so \
the textured figures' textures and bumps go through their filters, where POV-Ray looks them \
up at a point. At 16 samples a pixel that cost brings texture-cylinder and minification near \
half of POV-Ray's time: filtered, their renders take about 1.1 s where the same figures \
point-sampled take 0.66 and 0.36 s in process. The visible-priority figures do not \
supersample.";

pub const ENGINE: &str = "These rows hold texfrac's in-process render, point-sampled, to the \
trace time POV-Ray reports, and both sides sit near the target: POV-Ray's own trace of the \
quadrics took 0.62 s on this machine idle and 0.92 to 1.21 s beside other work. The quadrics \
at 16 samples spend 48% of their time finding the nearest object, 24% in Phong shading \
(square roots and divisions that normalise directions, `powf`), 7% in shadow rays and 14% in \
the pixel loop; none is large enough to win 10% alone while keeping the images bit for bit. \
Terrain-raytrace traces a pixel's samples sixteen at a time through the height field: of its \
1,018 M instructions at 128 x 128 (callgrind, one thread) the first hits' walk is 174 M, the \
shadow rays' 190 M, and shading and hit records most of the rest.";

pub const RENDERERS: &str = "Shading is most of both renderers' time on the Bezier figure: \
the shadow rays' Newton iterations on the patches, the same work in both (`derivatives` and \
`hit_in_rect` are 37% of the ray-traced render, Phong 9%). Visible priority is ahead only by \
what cutting pieces along the pixels saves against the ray tracer's camera rays, about 10%, \
which this machine's spread between runs can cover.";

pub const OBJECTS: &str = "The linear scan tests all 10,000 spheres' bounds for every ray \
and the BVH about a logarithm of them, so the ratio is far above its target (64 to 125 on \
this machine); the row also checks that both give the same image.";

#[cfg(feature = "embree")]
pub const TERRAIN_RANDOM: &str = "A random steep ray enters about 13.5 nodes of the height \
field's min/max quadtree and tests 1.6 cells; at that work the row stands near Embree's \
rate, with the robust flag off and on, and this machine's spread between runs decides the \
verdict.";

#[cfg(feature = "embree")]
pub const TERRAIN_SINGLE: &str = "45% of the camera rays hit; the rest leave through the sky, \
most of them after the root box test. A camera ray that enters the terrain's box visits 16.3 \
blocks of the min/max quadtree and tests 1.4 cells; callgrind counts 693 M instructions for \
the 200,704 camera rays and 525 M for the shadow rays, with 29 and 55 mispredicted branches \
a ray. Walks that visit fewer blocks cost more a step: a flat DDA over 8 x 8 children, 4 x 4 \
children tested at once with AVX, children chosen by crossing times, branch-free spans and a \
stackless maximum-mipmap descent were each measured, and none was faster.";

#[cfg(feature = "embree")]
pub const TERRAIN_PACKETS: &str = "A packet visits the union of the blocks its rays enter: \
19.8 blocks for sixteen camera rays, each block entered by about five of them. Of the packet \
path's 379 M instructions 39% are the AVX kernel, 22% the walk and 21% the triangle tests, \
which are the single-ray walk's. Embree's own packets of eight are slower than its single \
rays on this set, and still ahead of ours.";

#[cfg(feature = "embree")]
pub const SPHERES: &str = "A ray visits 13.4 nodes of the four-wide BVH and makes 2.0 sphere \
tests, about 2,200 instructions; the walk is latency-bound (about one instruction a cycle), \
the first loads of a shape record and of a node's boxes taking a quarter of the samples. \
Embree's eight-wide f32 nodes and 16-byte spheres are the gap: eight wide, the same rays \
would visit 9.2 nodes instead of 13.4. This Embree build's `rtcIntersect8` crashes on more \
than four spheres, so our packets race its single rays.";

#[cfg(feature = "embree")]
pub const MIXED_QUADRICS: &str = "Both trees cull alike (Embree calls our exact tests 3.785 \
times a ray, our tree 3.787), so the row races the two walks around the same tests: of our \
197 to 234 ms for 200,000 rays the exact tests are 60 to 81 ms and the walk about 140 ms, \
where Embree's walk and its calls back into Rust take about 125 ms. What is left to race is \
node visits, child ordering and the stack, and the row stands within a few percent of \
Embree's rate.";

pub const FILTER_ACCURACY: &str = "What is left on textured and bump-sphere is not texture \
lookups but shading that changes inside a pixel: hard shadow edges (the bump sphere without \
shadows: 0.89 codes, 0.23% over 8) and the bricks' mortar bevels, whose bumped normals turn \
within a pixel (textured without its bumps: 0.77 codes, 0.10%). Shading the mean normal is \
not the mean of the shading; filtering that would take a filter of the normals' spread (as \
Toksvig's or LEAN mapping do), which texfrac does not have.";

pub const FILTER_COST: &str = "The `box` filters integrate exactly, cell by cell of the MIP \
level they read: a footprint of up to 64 texels, about 10 whole and 31 cut cells a lookup on \
minification, where a point lookup reads one texel; and point-lookup renders skip the \
footprints they never read, which makes the ratio's denominator fast. `trilinear` reads 8 \
texels a lookup but blurs along the short side of a slanted footprint (textured 3.23 codes \
at 1.6x, minification 6.08 at 2x).";

pub const TERRAIN: &str = "The terrain's time is the midpoint displacement of every vertex \
and the mesh's triangle list; its bytes a vertex are the positions, normals and triangles \
the mesh keeps.";

pub const GROWTH: &str = "A growth exponent fitted over a few sizes on a shared machine: a \
slow spell during one size tilts the fitted slope.";

pub const TILES: &str = "Each level is its own `texfrac terrain --tile 1024` process that \
writes its png16 tiles to disk, so its rate includes encoding and writing them; its memory \
is the tiles in flight, not the terrain. The writer computes tiles on every core, so a core \
that other processes hold (see the load average above) is missing from the rate.";

pub const TILES_CHECK: &str = "`terrain check` reads OBJ and PLY tiles as text or records \
with streaming readers, where glb holds its arrays in binary buffers, so the text formats \
take longer to parse.";

pub const DASK: &str = "One worker process does the chunks the single process does plus \
distributed's scheduling and transfers; the `MALLOC_TRIM_THRESHOLD_` that distributed sets \
in its workers' environment is most of that overhead (the row without it is reported \
beside), and the rest is within this machine's spread between runs.";

pub const THREADS: &str = "Two copies of one latency-bound program run side by side on this \
machine at 0.78 to 0.92 of their speed alone, and other builds on the shared machine take a \
core at random moments, so one to three figures, different ones from run to run, fall \
under 1.8 in a run; while a load average near or above the core count holds the second \
core, two threads run no faster than one. Each render loop is cut into small jobs so that neither thread idles, \
and what stays serial (building the visible-priority renderer's task list, resolving \
visibility) takes a few milliseconds.";

pub const OBJECT_GROWTH: &str = "Loading a table is linear in its text (one line index for \
every position, materials by hash); what grows faster is memory: a million sphere tables \
take 3.4 GB while loading (the TOML span tree, about 1.4 KB a table, then the file model's \
624 bytes and the scene's objects), and a third of the million-sphere run is the kernel \
handing out and zeroing those pages. A point set holds the same spheres in 47 bytes each.";

pub const LARGE_MESHES: &str = "Reported, with no peer to hold them to. The load is the \
file's reading (PLY by texfrac's block reader, OBJ through tobj) and the BVH's build over \
the triangles, the larger part; a loaded triangle holds its share of the f64 vertices and \
normals, its three indices and its share of the BVH.";

pub const POINT_SET: &str = "The point set's time is reading the PLY, checking the points \
and building the set's BVH (leaves of eight spheres, two threads), then a 256 x 256 render; \
its memory is 32 bytes a sphere of centre and radius in f64, 4 of the BVH's primitive \
order and about 11 of its nodes.";

pub const FOREST: &str = "The mesh's triangles and BVH are held once, by the template every \
instance shares. An instance given as an `[[instance]]` table costs about 4.4 KB at the \
peak, where POV-Ray's `object { }` of a declared mesh costs 1.5 KB: 2.7 KB is the TOML \
parser's span tree of its table (the toml crate's `DeTable`, measured at 52 MiB for 20,000 \
such tables of 2.1 MiB of text), freed once the model is read; the rest is its object \
record (584 bytes, its placement and prototype boxed beside it), its placed shape and its \
share of the object BVH. A million instances would want their placements from a file, \
held as compactly as a point set's spheres.";

pub const OBJECTS_VS_POVRAY: &str = "POV-Ray parses its scene language and builds its \
bounding hierarchy in one thread (0.86 s and 0.33 s of its 2.0 s at 100,000 spheres); \
texfrac's load is a TOML parse, then a deserialisation and a validation per table, and the \
BVH build on two threads.";

#[cfg(feature = "embree")]
pub const BVH_BUILD: &str = "Both build on both cores. texfrac's builder is a binned SAH \
over f64 boxes, split down to single primitives (leaves of one, the walk's best on 10,000 \
spheres), with 16 bins on each of three axes at every node and a division a primitive and \
axis to bin it, where Embree bins in f32 with SIMD and stops at leaves of several \
primitives. Parallel subtrees and binning (this round) took the million spheres from 2.2 s \
to 0.8 s; the rest of the gap is that design.";
