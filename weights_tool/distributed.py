"""Data-parallel training across processes (PyTorch DistributedDataParallel).

`torchrun --standalone --nproc_per_node=N -m weights_tool train CONFIG` starts N processes with
RANK / WORLD_SIZE / MASTER_ADDR in the environment; a plain `python3 -m weights_tool train`
is one process and none of this touches the process group. Every rank runs the same
deterministic schedule (same seed: same takes, same batches, same scheduled-sampling draws) and
trains on its share of each global batch's lanes; gradients are averaged by DDP, the loss terms'
sums and counts are summed over ranks first so that N processes take the same steps as one
process on the same global batch, and the clamped predictions are exchanged so that every
rank's scheduled-sampling buffers stay identical. Rank 0 alone validates and writes files.
"""

import datetime
import os

import torch
import torch.distributed as dist


class Ranks:
    def __init__(self, device="cpu"):
        self.world = int(os.environ.get("WORLD_SIZE", "1"))
        self.rank = int(os.environ.get("RANK", "0"))
        self.device = torch.device(device)
        if self.world > 1:
            # gloo on CPU; nccl when the tensors live on a GPU. Validation on rank 0 can take
            # minutes while the others wait, hence the long timeout.
            backend = "nccl" if self.device.type == "cuda" else "gloo"
            if self.device.type == "cuda":
                self.device = torch.device("cuda", int(os.environ.get("LOCAL_RANK", "0")))
                torch.cuda.set_device(self.device)
            dist.init_process_group(backend, timeout=datetime.timedelta(hours=2))

    @property
    def main(self):
        return self.rank == 0

    def share(self, parts):
        """This rank's lanes of a global batch."""
        return parts[self.rank::self.world]

    def wrap(self, net):
        if self.world == 1:
            return net
        ids = [self.device.index] if self.device.type == "cuda" else None
        return torch.nn.parallel.DistributedDataParallel(net, device_ids=ids)

    def sum(self, t):
        if self.world > 1:
            dist.all_reduce(t)
        return t

    def gather_rows(self, mine, rows_per_rank):
        """Every rank's rows (rank q holds rows_per_rank[q] of them) in rank order."""
        if self.world == 1:
            return [mine]
        pad = max(rows_per_rank)
        padded = torch.zeros((pad,) + tuple(mine.shape[1:]), dtype=mine.dtype, device=mine.device)
        padded[:len(mine)] = mine
        out = [torch.empty_like(padded) for _ in range(self.world)]
        dist.all_gather(out, padded)
        return [o[:n] for o, n in zip(out, rows_per_rank)]

    def barrier(self):
        if self.world > 1:
            dist.barrier()

    def agree(self, flag):
        """Rank 0's decision (a bool) on every rank."""
        if self.world == 1:
            return flag
        t = torch.tensor([1.0 if flag else 0.0], device=self.device)
        dist.broadcast(t, 0)
        return bool(t.item())

    def close(self):
        if self.world > 1:
            dist.destroy_process_group()
