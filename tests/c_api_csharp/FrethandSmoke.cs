// Checks examples/unity/Frethand.cs against the C example: plays TAB through the P/Invoke binding
// (libfrethand_c.so) and compares every value with the C example's CSV of the same tab, which
// prints floats with 9 significant digits (an exact round trip); then the picking hand of the
// same tab through the binding.
//   mono FrethandSmoke.exe MODEL TAB EXAMPLE_CSV
using System;
using System.Globalization;
using System.IO;

static class FrethandSmoke
{
    static int Main(string[] args)
    {
        if (!Frethand.Library.Compatible) { Console.Error.WriteLine("ABI version mismatch"); return 1; }
        var rows = File.ReadAllLines(args[2]);
        int mismatches = 0, frames = 0;
        using (var model = Frethand.Model.Load(File.ReadAllBytes(args[0])))
        using (var synth = new Frethand.Synth(model))
        {
            synth.LoadTab(args[1]);
            synth.Start();
            for (int k = 1; k < rows.Length; ++k, ++frames)
            {
                double t = synth.Step();
                string[] f = rows[k].Split(',');
                var mine = new float[2 + synth.Pose.Length + synth.Rotations.Length + synth.Fingertips.Length];
                mine[0] = k - 1;
                mine[1] = float.Parse(f[1], CultureInfo.InvariantCulture); // time: 6 decimals
                if (Math.Abs(t - mine[1]) > 1e-6) ++mismatches;
                synth.Pose.CopyTo(mine, 2);
                synth.Rotations.CopyTo(mine, 2 + synth.Pose.Length);
                synth.Fingertips.CopyTo(mine, 2 + synth.Pose.Length + synth.Rotations.Length);
                if (f.Length != mine.Length) { Console.Error.WriteLine("row {0}: {1} fields", k, f.Length); return 1; }
                for (int i = 0; i < f.Length; ++i)
                    if (float.Parse(f[i], CultureInfo.InvariantCulture) != mine[i]) ++mismatches;
            }
            // Misuse through the binding surfaces as an exception with the C ABI's text.
            try { synth.ScheduleNote(0, 1, 0, 1); ++mismatches; }
            catch (Frethand.FrethandException e)
            {
                if (e.Status != Frethand.Status.InvalidArgument || !e.Message.Contains("string 0")) ++mismatches;
            }
        }
        if (Frethand.Synth.JointName(5, Frethand.Naming.Unity) != "LeftIndexProximal") ++mismatches;
        // The picking hand through the binding: its frames come, the plectrum turns with the
        // wrist (a unit rotation), its joints carry the right hand's names.
        using (var tab = Frethand.Tab.Read(File.ReadAllBytes(args[1]), Path.GetFileName(args[1])))
        using (var right = new Frethand.Picking(tab, Frethand.PickingMode.Pick))
        {
            if (right.Mode != Frethand.PickingMode.Pick || right.FrameCount < frames) ++mismatches;
            right.Frame(right.FrameCount / 2);
            var q = right.Plectrum;
            if (Math.Abs(q[6] * q[6] + q[7] * q[7] + q[8] * q[8] + q[9] * q[9] - 1) > 1e-5) ++mismatches;
            if (Frethand.Picking.JointName(5, Frethand.Naming.Unity) != "RightIndexProximal") ++mismatches;
        }
        Console.WriteLine("{0} frames, {1} mismatches (frethand {2})", frames, mismatches, Frethand.Library.Version);
        return mismatches == 0 && frames > 0 ? 0 : 1;
    }
}
