// The replay page's template, made from web/ by the build (node and esbuild: three.js and the
// page's script inlined into one HTML file) and carried in the library with .incbin, so that the
// saga executable writes pages wherever it runs. Without node and npm at configure time there is
// none, and saga says so when asked for a page.
#include <string_view>

namespace saga::bench::detail {

#ifdef SAGA_REPLAY_TEMPLATE
extern "C" const char saga_replay_template_begin[];
extern "C" const char saga_replay_template_end[];
__asm__(".pushsection .rodata\n"
        ".balign 16\n"
        ".global saga_replay_template_begin\n"
        ".hidden saga_replay_template_begin\n"
        "saga_replay_template_begin:\n"
        ".incbin \"" SAGA_REPLAY_TEMPLATE "\"\n"
        ".global saga_replay_template_end\n"
        ".hidden saga_replay_template_end\n"
        "saga_replay_template_end:\n"
        ".byte 0\n"
        ".popsection\n");

std::string_view replay_template() {
  return {saga_replay_template_begin, static_cast<std::size_t>(saga_replay_template_end - saga_replay_template_begin)};
}
#else
std::string_view replay_template() { return {}; }
#endif

}  // namespace saga::bench::detail
