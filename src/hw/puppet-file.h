/* SPDX-License-Identifier: MIT */
/* Private to src/hw: what the YAML reader needs from the rest of the puppet code. */
#ifndef AMBLER_HW_PUPPET_FILE_H
#define AMBLER_HW_PUPPET_FILE_H

#include "ambler/puppet.h"

/* Position range and no-load speed of a model from the model tables (amb_model_limits_fn). */
int amb_hw_model_limits(const char *model, struct amb_model_limits *out, void *ctx);

/* Defaults of every optional key. */
void amb_hw_puppet_defaults(struct amb_puppet *p);

#endif
