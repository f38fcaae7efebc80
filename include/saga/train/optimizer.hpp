#pragma once
// The optimiser step of a training run in one pass over each parameter: the gradient-norm clipping
// of torch::nn::utils::clip_grad_norm_ and the update of torch::optim::AdamW (decoupled weight
// decay, bias-corrected moments, no amsgrad), with the moments kept in the AdamW object's own
// state, so that checkpoints keep their format and a run may switch between the two.
// LibTorch's pair dispatches some 15 tensor operations per parameter; this is one loop.
#include <torch/torch.h>

namespace saga::train {

// Clips the gradients to a total 2-norm of `clip_norm` (0 = no clipping) and takes one AdamW step
// of `opt` (every group's lr, betas, eps and weight decay). Returns the gradients' total norm
// before clipping. Throws saga::Error for an amsgrad group or a gradient that is not float32.
double fused_adamw_step(torch::optim::AdamW& opt, double clip_norm);

}  // namespace saga::train
