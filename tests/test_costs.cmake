# Included by ctest (TEST_INCLUDE_FILES, after the discovered Catch2 entries): a COST for the
# unit entries that take seconds, so that on a fresh clone (no Testing/Temporary/CTestCostData.txt)
# `ctest -j2` starts them before the hundreds of short ones instead of in declaration order, where
# one that starts last leaves the other core idle until it ends. The figures are each entry's
# seconds in the ASan + UBSan stage of a quiet clean-clone run (2026-12-25 09:30, ctest -j2); the
# order, not the value, is what counts. A name no longer present is ignored by ctest.
set_tests_properties([==[SIGKILL at random points during large saves leaves the old or the new file whole]==] PROPERTIES COST 26.6)
set_tests_properties([==[model: undefined materials draw light grey with one warning, however many]==] PROPERTIES COST 26)
set_tests_properties([==[SIMD shading kernels match the scalar ones on every dispatch target]==] PROPERTIES COST 15.1)
set_tests_properties([==[batches by screen region hold to 64 threads, with the pixels of one and two]==] PROPERTIES COST 8.7)
set_tests_properties([==[round trips: every asset scene, and a scene after each kind of viewer edit]==] PROPERTIES COST 6.9)
set_tests_properties([==[a scene-wide triangle budget refuses what would exhaust memory]==] PROPERTIES COST 5.8)
set_tests_properties([==[ground truth: 16 x 16 rays agree with 32 x 32 to 45 dB on every accuracy scene]==] PROPERTIES COST 5.8)
set_tests_properties([==[SIMD marble stays within 1/255 of the scalar one where the sine peaks]==] PROPERTIES COST 4.5)
set_tests_properties([==[filtered solid textures: a receding plane is much nearer the ground truth, and the one-ray reference filters the same way]==] PROPERTIES COST 4.4)
set_tests_properties([==[the generator is deterministic and assets/textures holds its output]==] PROPERTIES COST 4.2)
set_tests_properties([==[perspective texcoords are exact to 1/1000 pixel on a grazing plane and on a sphere]==] PROPERTIES COST 3.5)
set_tests_properties([==[per-pixel spherical and cylindrical coordinates equal the projection of the surface point]==] PROPERTIES COST 3.3)
set_tests_properties([==[a still view costs nothing, a small move keeps the cut, patches off screen or facing away are not cut]==] PROPERTIES COST 3.3)
set_tests_properties([==[anisotropic: on a grazing plane it comes closer to the ground truth than trilinear]==] PROPERTIES COST 3)
set_tests_properties([==[SIMD kernels with a shadow lookup match the scalar ones on every dispatch target]==] PROPERTIES COST 2.9)
set_tests_properties([==[subdivided texcoords get better as the span shrinks and equal perspective at span 1]==] PROPERTIES COST 2.8)
set_tests_properties([==[multisampled frames agree across thread counts, edges resolved and debug views alike]==] PROPERTIES COST 2.7)
set_tests_properties([==[frames with more tiles than threads and Phong, trilinear and debug views agree across thread counts]==] PROPERTIES COST 2.3)
set_tests_properties([==[ground truth: a pixel whose samples split evenly between two objects goes to the lower index]==] PROPERTIES COST 2.3)
set_tests_properties([==[every scene under assets/scenes loads]==] PROPERTIES COST 2.3)
set_tests_properties([==[without the weld the sphere's seam and poles crack, and without stitching its patches do]==] PROPERTIES COST 2.1)
