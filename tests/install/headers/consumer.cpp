// A find_package(Vergence) program: the version from the generated header and a mesh from
// the runtime library, so that the link needs the installed static libraries.
#include <cstdio>

#include "base/version.h"
#include "runtime/scene/shapes.h"

int main() {
    // A box is six faces of two triangles.
    const vergence::runtime::Mesh box = vergence::runtime::make_box(0.5, 0.5, 0.5);
    std::printf("vergence %s, box of %zu triangles\n", vergence::kVersion, box.triangle_count());
    return box.triangle_count() == 12 ? 0 : 1;
}
