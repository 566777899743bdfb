/* Built against an installed frethand to prove that the C ABI's libraries are exported: linked
 * with frethand::c_static and again with frethand::c_shared. No model file is needed. */
#include <frethand/c_api.h>

#include <stdio.h>
#include <string.h>

int main(void) {
  const char garbage[] = "not a model";
  frethand_model* model = NULL;
  const frethand_status s = frethand_model_load_memory(garbage, sizeof garbage, &model);
  const char* name = frethand_joint_name(5, FRETHAND_NAMING_UNITY);
  printf("frethand %s (C ABI %d): %s, %s\n", frethand_version(), frethand_abi_version(),
         frethand_status_name(s), name ? name : "(null)");
  return frethand_abi_version() == FRETHAND_C_ABI_VERSION && s == FRETHAND_ERROR_BAD_MODEL &&
                 !model && name && strcmp(name, "LeftIndexProximal") == 0
             ? 0
             : 1;
}
