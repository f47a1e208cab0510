#include "nodes/register_all.h"

#include "framework/registry.h"
#include "nodes/denoise/register_denoise.h"
#include "nodes/eval/register_eval.h"
#include "nodes/filter/register_filter.h"
#include "nodes/image/register_image.h"
#include "nodes/io/register_io.h"
#include "nodes/mesh/register_mesh.h"
#include "nodes/register/register_register.h"
#include "nodes/transform/register_transform.h"
#include "nodes/types/register_types.h"

namespace mf {

void register_builtin(Registry& registry) {
  register_types(registry);
  register_io_formats(registry);
  register_image_nodes(registry);
  register_filter_nodes(registry);
  register_denoise_nodes(registry);
  register_eval_nodes(registry);
  register_transform_nodes(registry);
  register_mesh_nodes(registry);
  register_registration_nodes(registry);
}

}  // namespace mf
