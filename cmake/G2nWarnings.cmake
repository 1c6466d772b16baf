# Warnings for our own targets only (third-party headers come in as SYSTEM).
add_library(g2n_warnings INTERFACE)
target_compile_options(g2n_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual
  -Wnull-dereference -Wimplicit-fallthrough)

add_library(g2n_sanitize INTERFACE)
if(G2N_SANITIZE)
  target_compile_options(g2n_sanitize INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(g2n_sanitize INTERFACE -fsanitize=address,undefined)
endif()
