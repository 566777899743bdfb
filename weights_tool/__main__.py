"""python3 -m weights_tool {train CONFIG | export CHECKPOINT -o MODEL | fixtures | inspect MODEL}
(run from the repository root with Debian's /usr/bin/python3; `torchrun --standalone
--nproc_per_node=N -m weights_tool train CONFIG` trains with N data-parallel processes)."""

import argparse
import os
import sys

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m weights_tool", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("train", help="train a model from a JSON config")
    p.add_argument("config")
    p.add_argument("--out", help="output folder (default: the config's)")
    p.add_argument("--data", help="take folder (default: the config's; generated if missing)")
    p.add_argument("--cli", help="the frethand CLI that writes the takes")
    p.add_argument("--device", default="cpu",
                   help="torch device: cpu (default) or cuda (one GPU per process under torchrun)")
    p = sub.add_parser("export", help="checkpoint or plain state_dict -> model file")
    p.add_argument("checkpoint")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--dtype", choices=("fp32", "fp16", "bf16"), default="fp32",
                   help="storage of weights and biases (statistics and limits stay fp32)")
    p.add_argument("--activation", choices=("relu", "elu", "tanh", "sigmoid"),
                   help="activation of a plain state_dict (not stored in its tensors; "
                        "default relu); a training checkpoint carries its own")
    p = sub.add_parser("fixtures", help="regenerate the C++ parity fixtures")
    p.add_argument("--only", choices=("tests", "bench", "training"))
    p.add_argument("--data", help="take folder whose first test take feeds the round-trip "
                                  "fixtures (default: build/weights_tool/data)")
    p.add_argument("--cli", help="the frethand CLI (default: build/bin/frethand)")
    p = sub.add_parser("inspect", help="architecture, tensor table and checksums of a model file")
    p.add_argument("model")
    args = parser.parse_args(argv)

    if args.command == "train":
        from . import train
        train.train(args.config, args.out, args.data, args.cli, args.device)
    elif args.command == "export":
        from . import model_file, train
        act = {"relu": 0, "elu": 1, "tanh": 2, "sigmoid": 3}.get(args.activation)
        net = train.checkpoint_network(args.checkpoint, act)
        dtype = {"fp32": model_file.FP32, "fp16": model_file.FP16, "bf16": model_file.BF16}
        size = model_file.write_network(args.output, net, dtype[args.dtype])
        print(f"wrote {args.output}: {size} bytes")
    elif args.command == "fixtures":
        from . import fixtures, training_fixtures
        if args.only in (None, "tests", "bench"):
            sys.argv = [sys.argv[0]] + (["--only", args.only] if args.only else [])
            fixtures.main()
        if args.only in (None, "training"):
            training_fixtures.main(args.data, args.cli)
    elif args.command == "inspect":
        from . import inspect_model
        print(inspect_model.describe(args.model))
    return 0


if __name__ == "__main__":
    sys.exit(main())
