# Install rules and the Debian package (docs/install.md):
#   cmake --install build --prefix P    the binary, gltf-bake(1), bash and zsh completions, the docs
#   cpack -G DEB  (in the build folder) gltf-bake_<version>_<arch>.deb, Depends from dpkg-shlibdeps
include(GNUInstallDirs)
find_package(Python3 REQUIRED COMPONENTS Interpreter)

# The man page and the completions are made from the built program's --help (dist/cli_help.py), so
# a flag added or renamed in src/cli/ appears in them at the next build with no one editing them.
set(GB_DIST_OUT ${CMAKE_CURRENT_BINARY_DIR}/dist)
set(GB_DIST_SRC ${CMAKE_CURRENT_SOURCE_DIR}/dist)
file(MAKE_DIRECTORY ${GB_DIST_OUT})
add_custom_command(
  OUTPUT ${GB_DIST_OUT}/gltf-bake.1.gz
  COMMAND Python3::Interpreter -B ${GB_DIST_SRC}/gen_man.py $<TARGET_FILE:gltf-bake> ${GB_DIST_OUT}/gltf-bake.1.gz
  DEPENDS gltf-bake ${GB_DIST_SRC}/gen_man.py ${GB_DIST_SRC}/cli_help.py
  COMMENT "Man page gltf-bake(1) from gltf-bake --help" VERBATIM)
add_custom_command(
  OUTPUT ${GB_DIST_OUT}/gltf-bake.bash ${GB_DIST_OUT}/_gltf-bake
  COMMAND Python3::Interpreter -B ${GB_DIST_SRC}/gen_completions.py $<TARGET_FILE:gltf-bake>
          ${GB_DIST_OUT}/gltf-bake.bash ${GB_DIST_OUT}/_gltf-bake
  DEPENDS gltf-bake ${GB_DIST_SRC}/gen_completions.py ${GB_DIST_SRC}/cli_help.py
          ${GB_DIST_SRC}/gltf-bake.bash.in ${GB_DIST_SRC}/_gltf-bake.zsh.in
  COMMENT "bash and zsh completions from gltf-bake --help" VERBATIM)
add_custom_target(gltf-bake-dist ALL
  DEPENDS ${GB_DIST_OUT}/gltf-bake.1.gz ${GB_DIST_OUT}/gltf-bake.bash ${GB_DIST_OUT}/_gltf-bake)

install(TARGETS gltf-bake RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${GB_DIST_OUT}/gltf-bake.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
# bash-completion looks in <prefix>/share/bash-completion/completions for every prefix in
# XDG_DATA_DIRS and beside the command, loading the file named like the command on first use.
install(FILES ${GB_DIST_OUT}/gltf-bake.bash RENAME gltf-bake
        DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions)
# zsh: Debian's zsh reads /usr/share/zsh/vendor-completions (not site-functions) and, under any
# other prefix, site-functions (/usr/local/share/zsh/site-functions); the prefix is only known at
# install time (cpack installs under /usr whatever the build was configured with).
install(CODE "
  if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(gb_zsh_dir \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/zsh/vendor-completions\")
  else()
    set(gb_zsh_dir \"\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/zsh/site-functions\")
  endif()
  file(INSTALL DESTINATION \"\${gb_zsh_dir}\" TYPE FILE FILES \"${GB_DIST_OUT}/_gltf-bake\")")
# The docs keep the source tree's shape, so README's links (docs/...) and the docs' own
# (images/..., interpolation-modes.svg) resolve where they are installed.
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs
        FILES_MATCHING PATTERN "*.md" PATTERN "*.png" PATTERN "*.svg" PATTERN "*.jpg" PATTERN "*.gif")

# The Debian package. Depends come from dpkg-shlibdeps on the installed binary, so they name the
# Debian 12 packages of the libraries it links (libdraco, libstb, libstdc++6, libc6, ...). OSMesa
# is only dlopen'ed by render (src/render/context.cpp): a recommendation, not a dependency.
set(GB_PACKAGE_MAINTAINER "gltf-bake maintainers <maintainers@users.noreply.gltfbake.example>"
    CACHE STRING "Maintainer field of the .deb")
# No Homepage field unless one is given: the project has no public address yet, and a made-up one
# would send users nowhere (the field is optional in Debian policy 5.6.23).
set(GB_PACKAGE_HOMEPAGE "${CMAKE_PROJECT_HOMEPAGE_URL}" CACHE STRING "Homepage field of the .deb (empty: none)")

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME gltf-bake)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT ${GB_PACKAGE_MAINTAINER})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "reinterpret, loop, bake and render glTF 2.0 animations")
set(CPACK_PACKAGE_DESCRIPTION [=[gltf-bake is a command-line tool for glTF 2.0 animation in asset pipelines,
Makefiles and golden-file tests. It loads a .gltf or .glb (Draco-compressed
meshes included), reinterprets each animation sampler with the interpolation
you choose (step, linear/slerp, Hermite splines, Catmull-Rom,
Kochanek-Bartels, CUBICSPLINE, a cubic Bezier on the quaternion sphere or
Euler-angle curves), handles looping, bakes the result at a frame rate and
writes a valid glTF back with everything else left as it was. It also
samples and compares animations, and renders contact sheets headless through
OSMesa (libosmesa6, loaded only by the render command).]=])
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER ${GB_PACKAGE_MAINTAINER})
if(GB_PACKAGE_HOMEPAGE)
  set(CPACK_DEBIAN_PACKAGE_HOMEPAGE ${GB_PACKAGE_HOMEPAGE})
endif()
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS libosmesa6)
include(CPack)
