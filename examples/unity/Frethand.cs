// Frethand.cs: a P/Invoke binding of frethand's C ABI (include/frethand/c_api.h) for Unity.
//
// Setup: build frethand_c_shared and put the library in Assets/Plugins (libfrethand_c.so on
// Linux, frethand_c.dll on Windows, libfrethand_c.dylib on macOS); put this file anywhere under
// Assets. The model file (baseline.fhm) can go in StreamingAssets.
//
//   var model = Frethand.Model.Load(Path.Combine(Application.streamingAssetsPath, "baseline.fhm"));
//   var synth = new Frethand.Synth(model);            // the synth keeps the model alive
//   synth.ScheduleNote(2, 5, 0.0, 0.25);               // string 2, fret 5, at 0 s, for 0.25 s
//   synth.Start();
//   // every frame (one synth per thread; step at the synth's fps, 60 by default):
//   synth.Step();
//   bone.localRotation = synth.JointRotationUnity(j);  // j in hand.hpp joint order
//
// Conventions (c_api.h, docs/skeleton.md): Pose is the 31-value pose in the fretboard frame;
// Rotations (x, y, z, w per joint, local to the parent) and Fingertips are in the right-handed
// engine frame (x across the neck, y up from the board, z from the bridge towards the nut).
// Unity is left-handed: the *Unity helpers flip x, position (-x, y, z) and rotation
// (x, -y, -z, w), giving Unity coordinates relative to a "neck" transform whose -x runs across
// the neck and whose z runs from the bridge towards the nut.
//
// The picking (right) hand: Frethand.Picking over a Frethand.Tab, any frame on demand, its
// joints named by Picking.JointName (Unity's Right*); its pose is in the engine frame already.
//
//   var tab = Frethand.Tab.Read(File.ReadAllBytes(path), Path.GetFileName(path));
//   var right = new Frethand.Picking(tab, Frethand.PickingMode.Auto);
//   right.Frame(k);  bone.localRotation = right.JointRotationUnity(j);
//
// Step() and Frame() write into arrays their object owns: no managed allocation per frame.
using System;
using System.Runtime.InteropServices;
#if UNITY_2017_1_OR_NEWER
using UnityEngine;
#endif

namespace Frethand
{
    public enum Status
    {
        Ok = 0, NullArgument = 1, InvalidArgument = 2, BufferSize = 3, Io = 4, BadModel = 5,
        BadTab = 6, State = 7, Capacity = 8, OutOfMemory = 9, Unsupported = 10, Internal = 11,
        Network = 12
    }

    public enum Naming { Frethand = 0, Unity = 1, Ue5 = 2, Mixamo = 3 }

    public enum PickingMode { Pick = 0, Fingers = 1, Auto = 2 }

    // frethand_synth_options, field for field.
    [StructLayout(LayoutKind.Sequential)]
    public struct SynthOptions
    {
        public double Fps;          // 1..1000
        public double HandLength;   // metres, 0.12..0.26
        public int Ik;              // nonzero: IK refinement (paper §5.5)
        public uint NoteCapacity;   // 1..1048576

        public static SynthOptions Default
        {
            get { SynthOptions o; Native.frethand_synth_options_default(out o); return o; }
        }
    }

    public sealed class FrethandException : Exception
    {
        public readonly Status Status;
        public FrethandException(Status status, string message) : base(message) { Status = status; }
    }

    internal static class Native
    {
        const string Lib = "frethand_c";
        const UnmanagedType Utf8 = UnmanagedType.LPUTF8Str;

        [DllImport(Lib)] public static extern IntPtr frethand_version();
        [DllImport(Lib)] public static extern int frethand_abi_version();
        [DllImport(Lib)] public static extern IntPtr frethand_last_error();
        [DllImport(Lib)] public static extern IntPtr frethand_status_name(int status);
        [DllImport(Lib)] public static extern Status frethand_model_load_file([MarshalAs(Utf8)] string path, out IntPtr model);
        [DllImport(Lib)] public static extern Status frethand_model_load_memory(byte[] data, UIntPtr size, out IntPtr model);
        [DllImport(Lib)] public static extern void frethand_model_destroy(IntPtr model);
        [DllImport(Lib)] public static extern void frethand_synth_options_default(out SynthOptions options);
        [DllImport(Lib)] public static extern Status frethand_synth_create(IntPtr model, ref SynthOptions options, out IntPtr synth);
        [DllImport(Lib)] public static extern void frethand_synth_destroy(IntPtr synth);
        [DllImport(Lib)] public static extern Status frethand_synth_set_tuning(IntPtr synth, int[] midiNotes, UIntPtr count);
        [DllImport(Lib)] public static extern Status frethand_synth_schedule_note(IntPtr synth, int stringNumber, int fret, double onset, double duration);
        [DllImport(Lib)] public static extern Status frethand_synth_load_tab(IntPtr synth, [MarshalAs(Utf8)] string path, double tempoBpm, int track, out double endTime);
        [DllImport(Lib)] public static extern Status frethand_synth_load_tab_with(IntPtr synth, [MarshalAs(Utf8)] string path, double tempoBpm, int track, uint flags, out double endTime);
        public const uint LoadAsWritten = 1; // FRETHAND_LOAD_AS_WRITTEN
        [DllImport(Lib)] public static extern Status frethand_synth_start(IntPtr synth);
        [DllImport(Lib)] public static extern Status frethand_synth_start_from_pose(IntPtr synth, float[] pose, UIntPtr count);
        // Blittable arrays are pinned, not copied, so a step allocates nothing.
        [DllImport(Lib)] public static extern Status frethand_synth_step(IntPtr synth,
            [Out] float[] pose, UIntPtr poseCount, [Out] float[] rotations, UIntPtr rotationCount,
            [Out] float[] fingertips, UIntPtr fingertipCount, out double time);
        [DllImport(Lib)] public static extern int frethand_joint_parent(int joint);
        [DllImport(Lib)] public static extern IntPtr frethand_joint_name(int joint, int naming);
        [DllImport(Lib)] public static extern Status frethand_synth_bone_offsets(IntPtr synth, [Out] float[] offsets, UIntPtr count);
        [DllImport(Lib)] public static extern Status frethand_tab_read_memory(byte[] data, UIntPtr size, [MarshalAs(Utf8)] string name, double tempoBpm, int track, uint flags, out IntPtr tab);
        [DllImport(Lib)] public static extern void frethand_tab_destroy(IntPtr tab);
        [DllImport(Lib)] public static extern Status frethand_picking_create(IntPtr tab, int mode, double fps, double handLength, out IntPtr picking);
        [DllImport(Lib)] public static extern void frethand_picking_destroy(IntPtr picking);
        [DllImport(Lib)] public static extern int frethand_picking_mode_of(IntPtr picking);
        [DllImport(Lib)] public static extern UIntPtr frethand_picking_frame_count(IntPtr picking);
        [DllImport(Lib)] public static extern Status frethand_picking_frame(IntPtr picking, UIntPtr frame,
            [Out] float[] pose, UIntPtr poseCount, [Out] float[] rotations, UIntPtr rotationCount,
            [Out] float[] plectrum, UIntPtr plectrumCount);
        [DllImport(Lib)] public static extern IntPtr frethand_picking_joint_name(int joint, int naming);
        [DllImport(Lib)] public static extern Status frethand_picking_bone_offsets(IntPtr picking, [Out] float[] offsets, UIntPtr count);

        public static string Text(IntPtr p) { return p == IntPtr.Zero ? null : Marshal.PtrToStringAnsi(p); }

        public static void Check(Status s)
        {
            if (s != Status.Ok)
                throw new FrethandException(s, Text(frethand_status_name((int)s)) + ": " + Text(frethand_last_error()));
        }
    }

    public static class Library
    {
        public const int AbiVersion = 1; // FRETHAND_C_ABI_VERSION this binding was written for
        public static string Version { get { return Native.Text(Native.frethand_version()); } }
        public static bool Compatible { get { return Native.frethand_abi_version() == AbiVersion; } }
    }

    // A loaded network, shared read-only by any number of synths (and threads).
    public sealed class Model : IDisposable
    {
        internal IntPtr Handle;
        Model(IntPtr h) { Handle = h; }

        public static Model Load(string path)
        {
            IntPtr h;
            Native.Check(Native.frethand_model_load_file(path, out h));
            return new Model(h);
        }
        public static Model Load(byte[] bytes)
        {
            IntPtr h;
            Native.Check(Native.frethand_model_load_memory(bytes, (UIntPtr)bytes.Length, out h));
            return new Model(h);
        }

        public void Dispose() { Native.frethand_model_destroy(Handle); Handle = IntPtr.Zero; GC.SuppressFinalize(this); }
        ~Model() { Native.frethand_model_destroy(Handle); }
    }

    // One hand. Not thread-safe: use each Synth from one thread at a time.
    public sealed class Synth : IDisposable
    {
        public const int PoseSize = 31, JointCount = 21, FingertipCount = 4;
        public readonly float[] Pose = new float[PoseSize];
        public readonly float[] Rotations = new float[4 * JointCount];   // x, y, z, w per joint
        public readonly float[] Fingertips = new float[3 * FingertipCount]; // index..little
        public double Time { get; private set; }
        IntPtr handle;

        public Synth(Model model) : this(model, SynthOptions.Default) { }
        public Synth(Model model, SynthOptions options)
        {
            Native.Check(Native.frethand_synth_create(model.Handle, ref options, out handle));
        }

        public void SetTuning(int[] midiNotes) { Native.Check(Native.frethand_synth_set_tuning(handle, midiNotes, (UIntPtr)midiNotes.Length)); }
        // string 1..N (1 = highest-pitched), fret 0..24 (0 = open), seconds from frame 0.
        public void ScheduleNote(int stringNumber, int fret, double onset, double duration)
        {
            Native.Check(Native.frethand_synth_schedule_note(handle, stringNumber, fret, onset, duration));
        }
        // Replaces notes and tuning with a tab file's, as played through its repeats and jumps
        // (asWritten: each bar once, in written order); returns the end of its last note (s).
        public double LoadTab(string path, double tempoBpm = 0, int track = -1, bool asWritten = false)
        {
            double end;
            Native.Check(Native.frethand_synth_load_tab_with(handle, path, tempoBpm, track,
                asWritten ? Native.LoadAsWritten : 0u, out end));
            return end;
        }
        public void Start() { Native.Check(Native.frethand_synth_start(handle)); }
        public void Start(float[] pose) { Native.Check(Native.frethand_synth_start_from_pose(handle, pose, (UIntPtr)pose.Length)); }

        // The next frame into Pose, Rotations and Fingertips; returns its time (s).
        public double Step()
        {
            double t;
            Native.Check(Native.frethand_synth_step(handle, Pose, (UIntPtr)Pose.Length, Rotations,
                (UIntPtr)Rotations.Length, Fingertips, (UIntPtr)Fingertips.Length, out t));
            Time = t;
            return t;
        }

        // Each joint's constant offset from its parent (engine frame, x y z per joint).
        public float[] BoneOffsets()
        {
            var o = new float[3 * JointCount];
            Native.Check(Native.frethand_synth_bone_offsets(handle, o, (UIntPtr)o.Length));
            return o;
        }

        public static int JointParent(int joint) { return Native.frethand_joint_parent(joint); }
        public static string JointName(int joint, Naming naming) { return Native.Text(Native.frethand_joint_name(joint, (int)naming)); }

#if UNITY_2017_1_OR_NEWER
        // Right-handed engine frame -> Unity's left-handed one: mirror x.
        public Quaternion JointRotationUnity(int joint)
        {
            int i = 4 * joint;
            return new Quaternion(Rotations[i], -Rotations[i + 1], -Rotations[i + 2], Rotations[i + 3]);
        }
        // The wrist joint's local position (engine frame (pose0, pose1, -pose2), then x mirrored).
        public Vector3 WristPositionUnity { get { return new Vector3(-Pose[0], Pose[1], -Pose[2]); } }
        public Vector3 FingertipUnity(int finger) // 0 index .. 3 little
        {
            int i = 3 * finger;
            return new Vector3(-Fingertips[i], Fingertips[i + 1], Fingertips[i + 2]);
        }
#endif

        public void Dispose() { Native.frethand_synth_destroy(handle); handle = IntPtr.Zero; GC.SuppressFinalize(this); }
        ~Synth() { Native.frethand_synth_destroy(handle); }
    }

    // A tab read from its bytes (any format frethand reads; name: the file's, a format hint).
    public sealed class Tab : IDisposable
    {
        internal IntPtr Handle;
        Tab(IntPtr h) { Handle = h; }

        public static Tab Read(byte[] bytes, string name, double tempoBpm = 0, int track = -1)
        {
            IntPtr h;
            Native.Check(Native.frethand_tab_read_memory(bytes, (UIntPtr)bytes.Length, name, tempoBpm, track, 0u, out h));
            return new Tab(h);
        }

        public void Dispose() { Native.frethand_tab_destroy(Handle); Handle = IntPtr.Zero; GC.SuppressFinalize(this); }
        ~Tab() { Native.frethand_tab_destroy(Handle); }
    }

    // The picking (right) hand of a tab (procedural). Pose and Rotations are in the engine frame
    // (the picking frame is that frame: nothing is mirrored); Plectrum holds its grip centre and
    // tip (x, y, z each) and its rotation (x, y, z, w), zeros and the identity with the fingers.
    public sealed class Picking : IDisposable
    {
        public const int PlectrumFloats = 10;
        public readonly float[] Pose = new float[Synth.PoseSize];
        public readonly float[] Rotations = new float[4 * Synth.JointCount];
        public readonly float[] Plectrum = new float[PlectrumFloats];
        public readonly PickingMode Mode; // Pick or Fingers (Auto resolved)
        public readonly int FrameCount;   // to the tab's end + 0.5 s
        IntPtr handle;

        public Picking(Tab tab, PickingMode mode, double fps = 60, double handLength = 0.193)
        {
            Native.Check(Native.frethand_picking_create(tab.Handle, (int)mode, fps, handLength, out handle));
            Mode = (PickingMode)Native.frethand_picking_mode_of(handle);
            FrameCount = (int)Native.frethand_picking_frame_count(handle);
        }

        // Frame k (time k / fps) into Pose, Rotations and Plectrum.
        public void Frame(int k)
        {
            Native.Check(Native.frethand_picking_frame(handle, (UIntPtr)k, Pose, (UIntPtr)Pose.Length,
                Rotations, (UIntPtr)Rotations.Length, Plectrum, (UIntPtr)Plectrum.Length));
        }

        public float[] BoneOffsets()
        {
            var o = new float[3 * Synth.JointCount];
            Native.Check(Native.frethand_picking_bone_offsets(handle, o, (UIntPtr)o.Length));
            return o;
        }

        // The right hand's names: Unity's RightHand, RightThumbProximal, ...
        public static string JointName(int joint, Naming naming) { return Native.Text(Native.frethand_picking_joint_name(joint, (int)naming)); }

#if UNITY_2017_1_OR_NEWER
        public Quaternion JointRotationUnity(int joint)
        {
            int i = 4 * joint;
            return new Quaternion(Rotations[i], -Rotations[i + 1], -Rotations[i + 2], Rotations[i + 3]);
        }
        // The pose is in the engine frame already: only x is mirrored for Unity.
        public Vector3 WristPositionUnity { get { return new Vector3(-Pose[0], Pose[1], Pose[2]); } }
        public Vector3 PlectrumTipUnity { get { return new Vector3(-Plectrum[3], Plectrum[4], Plectrum[5]); } }
#endif

        public void Dispose() { Native.frethand_picking_destroy(handle); handle = IntPtr.Zero; GC.SuppressFinalize(this); }
        ~Picking() { Native.frethand_picking_destroy(handle); }
    }
}
